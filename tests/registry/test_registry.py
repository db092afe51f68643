"""The model registry (lookdev/registry/models.py) tested by construction: every model choice, every value, every form and
every operation on the GPU against its numpy twin, with stress values derived from the parameters' declared ranges;
GLSL/numpy name parity; and the typed choices' parser. Nothing here lists a model: a new registry entry is tested
by these loops."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from lookdev import SHADER_DIR
from lookdev.registry.config import CONFIGS, ShaderConfig, parse_config, twin_call
from lookdev.errors import LookdevError
from lookdev.registry.models import ALL_CHOICES
from lookdev.registry.choice import called_names, twin_namespace
from lookdev.shading.directions import direction_grid
from lookdev.registry.parameters import BY_NAME as PARAMS

MODEL_CHOICES = [c for c in ALL_CHOICES if c.ops]
_DEFINITION = r"\b(?:float|vec2|vec3|vec4|bool|int)\s+{}\s*\("


def _macro_names() -> set[str]:
    return {f"{c.macro_prefix}_{op.upper()}" for c in MODEL_CHOICES for op in c.ops}


def _forms(choice, variant):
    """A configuration for each form of the variant (its `form_by` choice's values), with the variant chosen."""
    base = ShaderConfig(diffuse="on_eq25") if choice.name != "diffuse" else ShaderConfig()
    if not choice.applies(base):
        base = replace(base, layered=True)      # the coat's choices
    assert choice.applies(base), f"{choice.name}: no base configuration it applies to"
    if not variant.form_by:
        return [replace(base, **{choice.name: variant.name})]
    return [replace(base, **{choice.name: variant.name, variant.form_by: form}) for form in variant.forms]


def _cases():
    for choice in MODEL_CHOICES:
        for variant in choice.values:
            for cfg in _forms(choice, variant):
                yield choice, variant, cfg


CASES = list(_cases())


def _id(case) -> str:
    choice, variant, cfg = case
    return f"{choice.name}={variant.name}" + (f"/{getattr(cfg, variant.form_by)}" if variant.form_by else "")


# -- name parity ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("case", CASES, ids=_id)
def test_every_called_function_exists_in_glsl_and_numpy(case):
    choice, variant, cfg = case
    glsl = "\n".join((SHADER_DIR / name).read_text() for name in choice.glsl_sources)
    twins = twin_namespace(choice.twin_modules)
    for op, template in variant.templates(cfg).items():
        for name in called_names(template) - _macro_names() - set(choice.supplied):
            assert re.search(_DEFINITION.format(name), glsl), f"{variant.name}.{op}: no GLSL function {name}"
            assert name in twins, f"{variant.name}.{op}: no numpy twin {name} in {choice.twin_modules}"


def test_every_variant_implements_every_operation_and_reads_declared_params():
    for choice in ALL_CHOICES:
        for variant in choice.values:
            if choice.ops:
                assert set(variant.ops) == set(choice.ops), (choice.name, variant.name)
            assert set(variant.params) <= set(PARAMS), (choice.name, variant.name)
        if choice.applies(ShaderConfig()) is False or choice.applies(ShaderConfig(diffuse="on_eq25")) is False:
            assert choice.when, f"{choice.name} does not always apply: say when it does"


# -- GPU against numpy, by construction -----------------------------------------------------------------------------
def _stress_values(name: str) -> np.ndarray:
    """Endpoints, default and a log-spaced middle of a declared float parameter's range."""
    p = PARAMS[name]
    lo = max(p.lo, 1e-3) if p.log else p.lo
    middle = np.sqrt(lo * p.hi) if p.log else 0.5 * (p.lo + p.hi)
    return np.unique([p.lo, p.default, middle, p.hi])


def _f32(x):
    return np.asarray(x, np.float32).astype(np.float64)


def _inputs(params: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Arrays for a macro's parameters: the direction grid for N, L, E (N = +z, grazing and L = -E included),
    cosines in [0, 1] for mu / x with s = sin, random albedos for rho, and every combination of the stress
    values of the declared parameters (sigma, shininess)."""
    dirs = direction_grid(6, 8)
    n = len(dirs)
    rng = np.random.default_rng(11)
    colours = np.concatenate([[[0.0] * 3, [1.0] * 3, [0.04] * 3], rng.uniform(0.0, 1.0, (n - 3, 3))])
    base = {"N": np.tile([0.0, 0.0, 1.0], (n, 1)), "L": dirs[:, 0], "E": dirs[:, 1], "R": dirs[:, 1],
            "rho": rng.uniform(0.0, 1.0, (n, 3)), "f0": colours}
    mu = np.concatenate([[0.0, 1e-6, 1e-3, 1.0], rng.uniform(0.0, 1.0, n - 4)])
    base.update(mu=mu, x=mu, NE=np.maximum(mu, 1e-4))
    # the coat's operations: cosines (N.L, N.E, L.H; ne floored as the callers floor it), indices of refraction over
    # the declared coat_ior range (its ends and default included), absorptions over coat_absorption's, and layered
    # terms / material parts as colours. n1 = 1 exactly is left to test_gpu_specular_layered's stiff set: with grazing
    # light the refracted cosine sqrt(1 - (1 - mu^2)) loses ~0.7% to fp32 cancellation at mu = 1e-3, and Eq 2's
    # exponent passes it on (the same code, a limit of fp32, not of a twin)
    lo, hi = PARAMS["coat_ior"].lo, PARAMS["coat_ior"].hi
    ior = np.concatenate([[lo, hi, PARAMS["coat_ior"].default], rng.uniform(lo, hi, n - 3)])
    a_hi = float(np.max(PARAMS["coat_absorption"].hi))
    alpha = np.concatenate([[[0.0] * 3, [a_hi] * 3, [1e-3] * 3], rng.uniform(0.0, a_hi, (n - 3, 3))])
    base.update(n_dot_l=mu, n_dot_e=rng.permutation(mu), l_dot_h=rng.permutation(mu), ne=np.maximum(mu, 1e-4),
                n1=ior, n2=rng.permutation(ior), alpha=alpha)
    # the lobes' sampling operations: uniforms u in [0, 1), half-vector cosines (sin^2 = 1 - cos^2), the cosines
    # N.L and E.h of the reflected direction (N.E is ne above)
    cos_h = np.concatenate([[1.0, 1e-3, 0.5], rng.uniform(0.0, 1.0, n - 3)])
    base.update(u=np.concatenate([[0.0, 0.5, 0.999], rng.uniform(0.0, 1.0, n - 3)]), cos_h=cos_h,
                sin2_h=1.0 - cos_h * cos_h, nl=np.maximum(rng.permutation(mu), 1e-4), eh=rng.permutation(mu))
    # the lobes' widening (specular_aa): kernel roughness^2 from 0 (no widening) over the clamp kappa = 0.18 to 1
    base.update(k2=np.concatenate([[0.0, 1e-6, 0.18, 1.0], rng.uniform(0.0, 0.18, n - 4)]))
    for name in ("top", "bottom_diffuse", "bottom_specular", "diffuse_part", "specular_part"):
        base[name] = rng.uniform(0.0, 2.0, (n, 3))
    swept = [p for p in params if p in PARAMS and PARAMS[p].kind == "float"]
    grids = np.meshgrid(*[_stress_values(p) for p in swept], indexing="ij")
    combos = np.stack([g.ravel() for g in grids], axis=-1) if swept else np.zeros((1, 0))
    out = {}
    for name in params:
        if name in swept:
            out[name] = np.repeat(combos[:, swept.index(name)], n)
        elif name == "s":
            continue
        else:
            out[name] = np.tile(base[name], (len(combos),) + (1,) * (base[name].ndim - 1))
    out = {k: _f32(v) for k, v in out.items()}
    if "s" in params:
        cos = out["mu" if "mu" in out else "x"]
        out["s"] = _f32(np.sqrt(np.maximum(1.0 - cos * cos, 0.0)))
    return out


def _rel_error(gpu, ref, floor_fraction=1e-3):
    floor = floor_fraction * max(np.abs(ref).max(), 1e-30)
    return (np.abs(gpu - ref) / np.maximum(np.abs(ref), floor)).max()


def _uniform_sets(variant) -> list[dict]:
    """Values of the uniforms a variant's templates read (`u_<param>`): each stress value of each parameter."""
    sets = [{}]
    for name in variant.params:
        if PARAMS[name].kind == "float":
            sets = [dict(s, **{name: float(v)}) for s in sets for v in _stress_values(name)]
    return sets


@pytest.fixture(scope="module")
def table_textures(gl_ctx):
    """Every declared pre-integrated table as a texture, bound at a unit below the inputs' (lookdev.render.gpu_eval)."""
    import importlib

    from lookdev.registry.config import tables

    out = {}
    for unit, (sampler, builder) in enumerate(tables().items(), start=4):
        module, _, function = builder.partition(":")
        t = np.ascontiguousarray(getattr(importlib.import_module(module), function)(), np.float32)
        tex = gl_ctx.texture((t.shape[1], t.shape[0]), t.shape[2], t.tobytes(), dtype="f4")
        tex.use(unit)
        out[sampler] = (unit, tex)
    yield out
    for _, tex in out.values():
        tex.release()


@pytest.mark.gpu
@pytest.mark.parametrize("case", CASES, ids=_id)
def test_gpu_matches_numpy_for_every_operation(case, gl_ctx, table_textures):
    from lookdev.render.gpu_eval import eval_glsl
    from lookdev.render.shaderlib import uniform_declarations

    choice, variant, cfg = case
    # the uniforms the configuration's program declares (a source may read the scene's, the environment's say)
    prelude = uniform_declarations([PARAMS[name] for name in dict.fromkeys(cfg.used_params() + variant.params)])
    for unit, tex in table_textures.values():
        tex.use(unit)
    samplers = {name: unit for name, (unit, _) in table_textures.items()}
    templates = variant.templates(cfg)
    for op, params in choice.ops.items():
        if called_names(templates[op]) & set(choice.supplied):
            continue                      # reads what the caller supplies (the environment): tested with it
        inputs = _inputs(params)
        expr = f"{choice.macro_prefix}_{op.upper()}({', '.join(params)})"
        for values in _uniform_sets(variant):
            scope = {f"u_{k}": np.float32(v).astype(np.float64) for k, v in values.items()}
            ref = np.asarray(twin_call(cfg, choice.name, op, scope, **inputs), np.float64)
            width = 1 if ref.ndim == 1 else ref.shape[-1]
            uniforms = {**{f"u_{k}": v for k, v in values.items()}, **samplers}
            gpu = eval_glsl(list(choice.glsl_sources), expr, inputs, cfg.defines(), out_components=width,
                            prelude=prelude, uniforms=uniforms, ctx=gl_ctx)
            gpu = gpu[:, 0] if width == 1 else gpu
            ref = np.broadcast_to(ref, gpu.shape)
            assert np.all(np.isfinite(gpu)) and np.all(np.isfinite(ref)), (op, expr, values)
            # the lobes' tap and fit tables (four channels) hold angles and levels that cross zero: their lookups
            # agree to 1e-5 of the largest entry (fp32 texel coordinates on a steep table: 31 x 6e-8 of a texel
            # times up to a radian per texel near grazing), not relatively near zero; so do the bend table's band-2
            # coefficients (sh_diffuse = bent), which cross zero along N.E
            floor = 1e-1 if width == 4 or op == "band2" else 1e-3
            assert _rel_error(gpu, ref, floor) <= 1e-4, (op, expr, values, _rel_error(gpu, ref, floor))


# -- typed choices ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("text, message", [
    ("bp-lambert:", "nothing after ':'"),
    ("bp-lambert:diffuse=", "must be CHOICE=VALUE"),
    ("bp-lambert:diffuse=on_eq25,diffuse=fon", "'diffuse' is given twice"),
    ("bp-lambert:diffuse=ggx2", r"diffuse='ggx2' is not one of lambert, on_full"),
    ("layered-bp-lambert:layered=maybe", "layered must be true or false"),
    ("bp-lambert:sh_bands=three", r"sh_bands must be an integer in \[2, 5\]"),
    ("bp-lambert:absorption=linear", "'absorption' does not apply .* only when the configuration is layered"),
    ("bp-lambert:sh_diffuse=eq28", "'sh_diffuse' does not apply .* Oren-Nayar"),
    ("bp-lambert:has_env=false", "must be CHOICE=VALUE"),   # a scene feature is derived, never chosen
])
def test_bad_overrides_name_the_choice_and_what_it_allows(text, message):
    with pytest.raises(LookdevError, match=message):
        parse_config(text)


def test_one_boolean_and_integer_reader():
    assert parse_config("bp-lambert:layered=yes,absorption=linear").layered is True
    assert parse_config("layered-bp-lambert:layered=off").layered is False
    assert parse_config("bp-lambert:sh_bands= 5").sh_bands == 5
    with pytest.raises(LookdevError, match="is not one of"):
        ShaderConfig(diffuse="nope")


def test_canonical_drops_what_does_not_apply_and_specialise_uses_the_declarations():
    a = replace(ShaderConfig(), absorption="linear", sh_diffuse="eq28", roughness_source="shininess")
    assert a.canonical() == ShaderConfig() and a.defines() == ShaderConfig().defines()
    on = ShaderConfig(diffuse="on_full")
    assert on.specialise(has_env=True, light_count=1, params={"sigma": 0.0}).diffuse == "lambert"
    assert on.specialise(has_env=True, light_count=1, params={"sigma": 0.1}).diffuse == "on_full"
    shi = replace(on, roughness_source="shininess")
    assert shi.specialise(has_env=True, light_count=1, params={"sigma": 0.0}).diffuse == "on_full"


def test_used_params_are_the_union_of_the_chosen_values():
    cfg = CONFIGS["layered-bp-oren-nayar"][0]
    used = set(cfg.used_params())
    assert {"shininess", "coat_ior", "coat_absorption"} <= used and "sigma" not in used and "f0" not in used
    assert "coat_absorption" not in replace(cfg, absorption="none").used_params()
    assert "sigma" in replace(cfg, roughness_source="sigma").used_params()


def test_labels_and_roughness_choices_come_from_the_declarations():
    """A configuration names its lobe's and model's declared family, and only a model that declares the Oren-Nayar
    roughness pair gets the choices that adapt it (roughness_source, sh_diffuse) and the sigma slider."""
    assert parse_config("bp-lambert:specular=ggx").label() == "ggx + lambert"
    assert parse_config("bp-lambert").label() == "blinn-phong + lambert"
    assert parse_config("layered-bp-lambert").label().startswith("layered blinn-phong + lambert")
    diffuse = next(c for c in ALL_CHOICES if c.name == "diffuse")
    for v in diffuse.values:
        cfg = replace(ShaderConfig(), diffuse=v.name)
        assert cfg.applies("roughness_source") is v.reads_sigma and cfg.applies("sh_diffuse") is v.reads_sigma
        assert ("sigma" in cfg.used_params()) is (v.reads_sigma and cfg.roughness_source == "sigma")
        assert set(v.params) <= set(cfg.used_params())
        assert cfg.defines()["DIFFUSE_READS_SIGMA"] == str(int(v.reads_sigma))

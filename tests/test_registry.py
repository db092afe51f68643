"""The model registry (lookdev/models.py) tested by construction: every model choice, every value, every form and
every operation on the GPU against its numpy twin, with stress values derived from the parameters' declared ranges;
GLSL/numpy name parity; and the typed choices' parser. Nothing here lists a model: a new registry entry is tested
by these loops."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from lookdev import SHADER_DIR
from lookdev.config import CONFIGS, ShaderConfig, parse_config, twin_call
from lookdev.errors import LookdevError
from lookdev.models import ALL_CHOICES
from lookdev.registry import called_names, twin_namespace
from lookdev.shading.directions import direction_grid
from lookdev.shading.params import BY_NAME as PARAMS

MODEL_CHOICES = [c for c in ALL_CHOICES if c.ops]
_DEFINITION = r"\b(?:float|vec2|vec3|vec4|bool|int)\s+{}\s*\("


def _macro_names() -> set[str]:
    return {f"{c.macro_prefix}_{op.upper()}" for c in MODEL_CHOICES for op in c.ops}


def _forms(choice, variant):
    """A configuration for each form of the variant (its `form_by` choice's values), with the variant chosen."""
    base = ShaderConfig(diffuse="on_eq25") if choice.name != "diffuse" else ShaderConfig()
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
        for name in called_names(template) - _macro_names():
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
    base = {"N": np.tile([0.0, 0.0, 1.0], (n, 1)), "L": dirs[:, 0], "E": dirs[:, 1],
            "rho": rng.uniform(0.0, 1.0, (n, 3))}
    mu = np.concatenate([[0.0, 1e-6, 1e-3, 1.0], rng.uniform(0.0, 1.0, n - 4)])
    base.update(mu=mu, x=mu)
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


def _rel_error(gpu, ref):
    floor = 1e-3 * max(np.abs(ref).max(), 1e-30)
    return (np.abs(gpu - ref) / np.maximum(np.abs(ref), floor)).max()


@pytest.mark.gpu
@pytest.mark.parametrize("case", CASES, ids=_id)
def test_gpu_matches_numpy_for_every_operation(case, gl_ctx):
    from lookdev.gpu_eval import eval_glsl

    choice, variant, cfg = case
    for op, params in choice.ops.items():
        inputs = _inputs(params)
        macro = f"{choice.macro_prefix}_{op.upper()}"
        expr = f"{macro}({', '.join(params)})"
        ref = np.asarray(twin_call(cfg, choice.name, op, **inputs), np.float64)
        width = 1 if ref.ndim == 1 else ref.shape[-1]
        gpu = eval_glsl(list(choice.glsl_sources), expr, inputs, cfg.defines(), out_components=width, ctx=gl_ctx)
        gpu = gpu[:, 0] if width == 1 else gpu
        ref = np.broadcast_to(ref, gpu.shape)
        assert np.all(np.isfinite(gpu)) and np.all(np.isfinite(ref)), (op, expr)
        assert _rel_error(gpu, ref) <= 1e-4, (op, expr, _rel_error(gpu, ref))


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

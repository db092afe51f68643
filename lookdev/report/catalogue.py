"""What the report compares: every approximation of Gotanda 2012 the project implements, its reference, the
parameters it is measured at, and the configuration timed for it. Equation numbers refer to
equations.md (the project's math reference, shared/docs/).

Direct-light approximations are measured on a dense direction grid (numpy float64 twins, checked against the GPU)
and on shader-ball images under real environments (Monte Carlo of the environment with each BRDF, common random
numbers). Image-based-lighting approximations are measured on shader-ball images: the renderer's output against
the Monte Carlo ground truth of the same configuration's full BRDF. The IBL tier rows (`_tier_rows`) are derived
from the registry's `diffuse_ibl` and `specular_ibl` values.
"""

from __future__ import annotations

from dataclasses import dataclass

SIGMAS = (0.25, 0.5, 1.0)
# Lacquer (Gotanda 2012 Figure 3a; lookdev/presets/lacquer.toml): a coat over a coloured base, n1 != n2
LACQUER = {"base_color": (0.55, 0.06, 0.04), "shininess": 40.0, "specular_scale": 1.0, "coat_ior": 1.5,
           "base_ior": 1.7, "coat_shininess": 3000.0, "coat_absorption": (0.02, 0.05, 0.12)}
ON_IMAGE = {"sigma": 0.5, "shininess": 8.0}        # sigma = sqrt(2/8) = 0.5 (Eq 21) for the shininess forms


@dataclass(frozen=True)
class Approx:
    key: str
    family: str
    label: str
    equation: str
    config: str                 # the approximation as measured (debug views isolate the term)
    reference: str              # its reference configuration ("" for the reference row itself)
    timed: str                  # the configuration timed (full material), in `scene`
    scene: str                  # "direct" or "ibl"
    grid_params: tuple = ()     # ((name, value), ...) tuples, one per parameter set of the grid
    image_params: tuple = ()    # ((name, value), ...)
    kind: str = "direct"        # "direct": BRDF vs BRDF; "ibl": renderer vs Monte Carlo
    render_params: tuple = ()   # values only the approximation reads (ibl_samples, sh_window): set in the rendered
                                # image and the timed case, not in the Monte Carlo reference
    group: str = ""             # an IBL tier group ("diffuse IBL", ...): its rows go into the tier table
    tier: str = ""              # the tier's name within its group (one per row of the tier table)


def _sig(sigmas=SIGMAS):
    return tuple((("sigma", s),) for s in sigmas)


def _shi(sigmas=SIGMAS):
    return tuple((("shininess", 2.0 / (s * s)),) for s in sigmas)


_ON_IMG = tuple(ON_IMAGE.items())
_LAQ = tuple(LACQUER.items())
_LAQ_GRID = tuple(_LAQ[:-1] + (("coat_absorption", a),) for a in ((0.02, 0.05, 0.12), (0.1, 0.1, 0.1),
                                                                 (0.2, 0.2, 0.2)))
_LAYER_REF = "layered-bp-lambert:absorption=exact,bottom_fresnel=exact,layer_solo=bottom"
_ON_REF = "bp-on-full:debug_view=diffuse"
_DIFFUSE_REF = "on_full"       # the diffuse model the others are measured against
_SHININESS_GRID = tuple((("shininess", s),) for s in (1.0, 5.0, 10.0, 30.0, 100.0, 1000.0))
# the value a lobe's parameter is measured at under IBL (a parameter not listed: its declared default)
_LOBE_AT = {"shininess": 30.0, "roughness": 0.5}


def _with(text: str, **choices) -> str:
    """The configuration `text` with `choices` set, as text (lookdev.registry.named_config: the overrides that apply)."""
    from dataclasses import replace

    from ..registry.named_config import NamedConfig
    held = NamedConfig.parse(text)
    return NamedConfig(held.base, replace(held.cfg, **choices)).text


def _named(**choices) -> str:
    """The shortest text of the configuration `bp-on-full` + `choices`: a named configuration that is exactly it
    (the direct rows time `bp-fon`, not `bp-on-full:diffuse=fon`), else the overrides of bp-on-full."""
    from ..registry.config import CONFIGS
    from ..registry.named_config import NamedConfig
    target = NamedConfig.parse(_with("bp-on-full", **choices)).cfg
    texts = [NamedConfig(name, target).text for name in CONFIGS]
    exact = [t for t in texts if NamedConfig.parse(t).cfg == target]
    return min(exact, key=lambda t: (t.count("="), texts.index(t)))


def _family_root(choice, v):
    """The value at the end of `v`'s declared reference chain (its family's reference)."""
    seen = set()
    while v.reference and v.name not in seen:
        seen.add(v.name)
        v = choice.variant(v.reference)
    return v


def _roughness_grid(root) -> tuple[tuple, tuple]:
    """(grid params, image params) of a family from its reference's declared roughness: the Oren-Nayar sigma at
    SIGMAS (image: ON_IMAGE), another parameter at a quarter, half and all of its declared range (image: half)."""
    from ..registry.parameters import BY_NAME as PARAMS
    if root.reads_sigma or not root.roughness:
        return _sig(), _ON_IMG
    p = PARAMS[root.roughness]
    at = [p.lo + (p.hi - p.lo) * t for t in (0.25, 0.5, 1.0)]
    return tuple(((p.name, a),) for a in at), ((p.name, at[1]),)


def _diffuse_rows() -> tuple:
    """One row per diffuse model of the registry (lookdev.registry.models.DIFFUSE), in the family of its declared
    reference chain (the Oren-Nayar models and Lambert against the full model; a model that is its own reference
    in its own family), each family's reference first, then the shipped Eq 25 with roughness from the shininess
    (bp-oren-nayar) after its model."""
    from ..registry.models import DIFFUSE
    roots = {v.name: _family_root(DIFFUSE, v) for v in DIFFUSE.values}
    order = list(dict.fromkeys(r.name for r in roots.values()))
    models = sorted(DIFFUSE.values, key=lambda v: (order.index(roots[v.name].name), bool(v.reference)))
    rows = []
    for v in models:
        root = roots[v.name]
        family = f"{root.family or root.doc} (direct)"
        timed = _named(diffuse=v.name)
        ref = _with(_named(diffuse=root.name), debug_view="diffuse") if v.reference else ""
        grid, image = _roughness_grid(root)
        rows.append(Approx(v.name, family, v.doc, v.cite, _with(timed, debug_view="diffuse"), ref, timed, "direct",
                           grid, image))
        if v.name == "on_eq25":
            rows.append(Approx("on_eq25_shininess", family, "Eq 25 (shininess, shipped)",
                               "Eq 21 + Eq 25", "bp-oren-nayar:debug_view=diffuse",
                               "bp-oren-nayar:diffuse=on_full,debug_view=diffuse", "bp-oren-nayar", "direct", _shi(),
                               _ON_IMG))
    return tuple(rows)


def _coat_rows() -> tuple:
    """The layered direct rows: the exact reference (Eq 2 + Eq 4), each other absorption law and bottom Fresnel of
    the registry against it with the other at its exact form (approximations first, then no absorption), and the
    paper's approximation (Eq 3 + Eq 5)."""
    from ..registry.models import ABSORPTION, BOTTOM_FRESNEL

    def row(key, label, eq, absorption, fresnel, ref=_LAYER_REF):
        timed = f"layered-bp-lambert:absorption={absorption},bottom_fresnel={fresnel}"
        return Approx(key, "layered (direct)", label, eq, timed + ",layer_solo=bottom", ref, timed, "direct",
                      _LAQ_GRID, _LAQ)

    rows = [row("layer_exact", "Eq 2 + Eq 4 (reference)", "Eq 2, Eq 4", "exact", "exact", "")]
    rows += [row(f"abs_{v.name}", f"{v.doc} absorption" if v.name != "none" else v.doc, v.cite or "-", v.name,
                 "exact") for v in sorted(ABSORPTION.values, key=lambda v: v.name == "none") if v.name != "exact"]
    rows += [row(f"fresnel_{v.name}", f"{v.name} bottom Fresnel", v.cite, "exact", v.name)
             for v in BOTTOM_FRESNEL.values if v.name != "exact"]
    rows.append(row("layer_approx", "Eq 3 + Eq 5 (paper)", "Eq 3, Eq 5", "linear", "constant"))
    return tuple(rows)


def _normalisation_rows() -> tuple:
    """One row per Blinn-Phong normalisation of the registry, the default (exact K(s)) the reference."""
    from ..registry.models import NORMALIZATION
    ref = "bp-lambert:debug_view=specular"
    rows = []
    for v in NORMALIZATION.values:
        default = v.name == NORMALIZATION.default
        config = ref if default else f"bp-lambert:normalization={v.name},debug_view=specular"
        rows.append(Approx(f"norm_{v.name}", "Blinn-Phong normalisation", v.doc + (" (reference)" if default else ""),
                           v.cite, config, "" if default else ref,
                           "bp-lambert" if default else f"bp-lambert:normalization={v.name}", "direct",
                           _SHININESS_GRID, (("shininess", 5.0),)))
    return tuple(rows)


DIRECT = _diffuse_rows() + _coat_rows() + _normalisation_rows()


def _lobe_rows() -> list:
    """One row per specular lobe of the registry (lookdev.registry.models.SPECULAR): its IBL against Monte Carlo of itself."""
    from ..registry.models import SPECULAR
    from ..registry.parameters import BY_NAME as PARAMS
    rows = []
    for v in SPECULAR.values:
        params = tuple((p, _LOBE_AT.get(p, PARAMS[p].default)) for p in v.params)
        at = ", ".join(f"{p} = {value:g}" for p, value in params)
        config = f"bp-lambert:specular={v.name}"
        rows.append(Approx(f"ibl_{v.name}_specular", f"specular IBL, {v.family or v.name}", f"{v.doc}, {at}", v.cite,
                           config + ",debug_view=specular", config + ",debug_view=specular", config, "ibl",
                           image_params=params, kind="ibl"))
    return rows


def _ibl_rows() -> tuple:
    from ..registry.models import SH_BANDS, SH_DIFFUSE
    bands = range(SH_BANDS.lo, SH_BANDS.hi + 1)
    return tuple(
        [Approx(f"sh{b}_lambert", "SH diffuse IBL, Lambert", f"SH {b} bands", "RH 2001",
                f"bp-lambert:sh_bands={b},debug_view=diffuse", _LAMBERT_MC, f"bp-lambert:sh_bands={b}", "ibl",
                image_params=(), kind="ibl") for b in bands]
        + [Approx(f"on_{v.name}_sh3", "SH diffuse IBL, Oren-Nayar Eq 25", f"{v.doc}, SH 3", v.cite or "-",
                  f"bp-oren-nayar:sh_diffuse={v.name},sh_bands=3,debug_view=diffuse", _ON_MC,
                  f"bp-oren-nayar:sh_diffuse={v.name},sh_bands=3", "ibl", image_params=_ON_IMG, kind="ibl")
           for v in SH_DIFFUSE.values]
        + [Approx(f"on_eq28_29_sh{b}", "SH diffuse IBL, Oren-Nayar Eq 25", f"Eq 28-29, SH {b}", "Eq 28-29",
                  f"bp-oren-nayar:sh_diffuse=eq28_29,sh_bands={b},debug_view=diffuse", _ON_MC,
                  f"bp-oren-nayar:sh_diffuse=eq28_29,sh_bands={b}", "ibl", image_params=_ON_IMG, kind="ibl")
           for b in bands if b != 3]
        + [Approx(f"on_{v.name}_irradiance_map", "SH diffuse IBL, Oren-Nayar Eq 25", f"{v.doc}, irradiance map",
                  v.cite, f"bp-oren-nayar:sh_diffuse={v.name},diffuse_ibl=irradiance_map,debug_view=diffuse", _ON_MC,
                  f"bp-oren-nayar:sh_diffuse={v.name},diffuse_ibl=irradiance_map", "ibl", image_params=_ON_IMG,
                  kind="ibl") for v in SH_DIFFUSE.values if v.name in _ON_IRRADIANCE_MAP]
        + [Approx("libl_linear", "layered IBL (bottom layer)", "Eq 6-9 + Eq 3 + Eq 5 (paper)", "Eq 6-9",
                  "layered-bp-lambert:layer_solo=bottom,layered_ibl=linear,absorption=linear,bottom_fresnel=constant",
                  _LAYER_REF, "layered-bp-lambert:layered_ibl=linear,absorption=linear,bottom_fresnel=constant",
                  "ibl", image_params=_LAQ, kind="ibl"),
           Approx("libl_linear_fexact", "layered IBL (bottom layer)", "Eq 6-9 + Eq 3, exact Fresnel", "Eq 6-9, Eq 4",
                  "layered-bp-lambert:layer_solo=bottom,layered_ibl=linear,absorption=linear,bottom_fresnel=exact",
                  _LAYER_REF, "layered-bp-lambert:layered_ibl=linear,absorption=linear,bottom_fresnel=exact", "ibl",
                  image_params=_LAQ, kind="ibl"),
           Approx("libl_exponential", "layered IBL (bottom layer)", "exponential forms", "EQ.md section 2 (exp)",
                  "layered-bp-lambert:layer_solo=bottom,layered_ibl=exponential,absorption=exact,bottom_fresnel=exact",
                  _LAYER_REF, "layered-bp-lambert:layered_ibl=exponential,absorption=exact,bottom_fresnel=exact",
                  "ibl", image_params=_LAQ, kind="ibl"),
           *(Approx(f"libl_refracted{key}", "layered IBL (bottom layer)", f"refracted paths, {what}",
                    "Eq 2, Eq 4 under IBL",
                    f"layered-bp-lambert:layer_solo=bottom,layered_ibl=refracted,absorption=exact,bottom_fresnel=exact"
                    f"{tier}", _LAYER_REF,
                    f"layered-bp-lambert:layered_ibl=refracted,absorption=exact,bottom_fresnel=exact{tier}", "ibl",
                    image_params=_LAQ, kind="ibl")
             for key, what, tier in (("_sh3", "SH 3", ""), ("", "irradiance map", ",diffuse_ibl=irradiance_map")))]
        + _whole_layered_rows()
        + _lobe_rows())


# the whole layered material (both layers, what the user sees) against the Monte Carlo of its BRDF: the paper's tiers
# and the best real-time ones (docs/ibl_tiers.md, "Layered materials"; benchmarks/bench_ibl_layered.py)
_BEST_LAYERED = "diffuse_ibl=irradiance_map,layered_ibl=refracted,specular_ibl=importance,env_lights=true"


def _preset(name: str) -> tuple[str, tuple]:
    """(configuration, parameters) of a bundled preset (lookdev/presets/NAME.toml)."""
    import tomllib

    from ..scene.presets import preset_path

    data = tomllib.loads(preset_path(name).read_text())
    return data["config"], tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in data["params"].items())


def _whole_layered_rows() -> list:
    rows = []
    for name in ("lacquer", "skin"):
        config, params = _preset(name)
        for key, what, choices in (("paper", "the paper's tiers", ""),
                                   ("best", "importance 64 + env_lights, refracted, irradiance map", _BEST_LAYERED)):
            text = config + (":" + choices if choices else "")
            rows.append(Approx(f"lwhole_{name}_{key}", "layered IBL (whole material)", f"{name}: {what}",
                               "section 2 + specular_ibl", text, config, text, "ibl", image_params=params,
                               kind="ibl", render_params=(("ibl_samples", 64),) if choices else ()))
    return rows


_LAMBERT_MC = "bp-lambert:debug_view=diffuse"
# the SH adaptations also measured on the exact irradiance table (diffuse_ibl = irradiance_map): without SH truncation
_ON_IRRADIANCE_MAP = ("exact", "bent")
_ON_MC = "bp-oren-nayar:debug_view=diffuse"

# -- image-based lighting tiers: every value of DIFFUSE_IBL and SPECULAR_IBL (lookdev/registry/models.py), with the values of
# the parameters it reads measured at TIER_VALUES; a value declared there gets its rows here without an edit.
TIER_VALUES = {"sh_window": (0.0, 4.0, 8.0),     # no window, and two Sloan 2017 widths W (bands)
               "ibl_samples": (8, 32, 64)}       # lobe samples per pixel
_KEY_LETTER = {"sh_window": "w", "ibl_samples": "n"}  # row keys: dibl_sh_b3_w4, sibl_importance_n32_s64, ...
TIER_SH_BANDS = (3, 5)                           # the SH tier at the paper's bands and the most the program has
TIER_SHININESS = (16.0, 64.0, 512.0)             # the specular targets, f0 0.04
GROUPS = ("diffuse IBL", "specular IBL", "whole material")


def _settings(variant) -> list[tuple[tuple, str]]:
    """(render_params, label suffix) of each measured setting of a tier value: the product of TIER_VALUES over
    the parameters it reads (a parameter TIER_VALUES does not list stays at its declared default)."""
    from itertools import product

    names = [p for p in variant.params if p in TIER_VALUES]
    out = []
    for values in product(*(TIER_VALUES[p] for p in names)):
        params = tuple(zip(names, values))
        words = []
        for name, value in params:
            if name == "sh_window":
                words.append(f"window W = {value:g}" if value else "no window")
            else:
                words.append(f"{value:g} {'samples' if name == 'ibl_samples' else name}")
        out.append((params, ", ".join(words)))
    return out


def _key(*parts) -> str:
    return "_".join(str(p).replace(".", "p").replace(" ", "") for p in parts if p != "")


def _diffuse_tiers() -> list[tuple[str, str, tuple, str]]:
    """(key part, configuration overrides, render_params, tier label) of every diffuse IBL tier."""
    from ..registry.models import DIFFUSE_IBL
    out = []
    for v in DIFFUSE_IBL.values:
        bands = TIER_SH_BANDS if v.name == DIFFUSE_IBL.default else (None,)
        for b in bands:
            for params, words in _settings(v):
                over = f"diffuse_ibl={v.name}" + (f",sh_bands={b}" if b else "")
                label = ", ".join(x for x in (v.name, f"{b} bands" if b else "", words) if x)
                out.append((_key(v.name, f"b{b}" if b else "", *(f"{_KEY_LETTER[n]}{x:g}" for n, x in params)), over,
                            params, label))
    return out


def _specular_tiers() -> list[tuple[str, str, tuple, str]]:
    """(key part, configuration overrides, render_params, tier label) of every specular IBL tier: each value of
    SPECULAR_IBL at each setting, and, with the environment's bright texels split off as exact lights
    (`env_lights`, lookdev/environment/lights.py), each value at its most accurate setting (the last one)."""
    from ..registry.models import ENV_LIGHTS, SPECULAR_IBL
    out = []
    for v in SPECULAR_IBL.values:
        settings = _settings(v)
        for params, words in settings:
            out.append((_key(v.name, *(f"{_KEY_LETTER[n]}{x:g}" for n, x in params)), f"specular_ibl={v.name}", params,
                        ", ".join(x for x in (v.name, words) if x)))
        params, words = settings[-1]
        out.append((_key(v.name, *(f"{_KEY_LETTER[n]}{x:g}" for n, x in params), "lights"),
                    f"specular_ibl={v.name},{ENV_LIGHTS.name}=true", params,
                    ", ".join(x for x in (v.name, words, "bright texels as lights") if x)))
    return out


def _tier_rows() -> list:
    from ..registry.models import DIFFUSE_IBL, SPECULAR_IBL
    cite = {v.name: v.cite for c in (DIFFUSE_IBL, SPECULAR_IBL) for v in c.values}

    def eq(over):
        return "; ".join(cite[x.split("=")[1]] for x in over.split(",") if x.split("=")[0] in ("diffuse_ibl",
                                                                                            "specular_ibl"))

    rows = [Approx(f"dibl_{k}", "diffuse IBL tiers (Lambert)", label, eq(over),
                   f"bp-lambert:{over},debug_view=diffuse", _LAMBERT_MC, f"bp-lambert:{over}", "ibl", kind="ibl",
                   render_params=params, group="diffuse IBL", tier=label)
            for k, over, params, label in _diffuse_tiers()]
    for s in TIER_SHININESS:
        rows += [Approx(f"sibl_{k}_s{s:g}", f"specular IBL tiers, s = {s:g}", label, eq(over),
                        f"bp-lambert:{over},debug_view=specular", "bp-lambert:debug_view=specular",
                        f"bp-lambert:{over}", "ibl", image_params=(("shininess", s),), kind="ibl",
                        render_params=params, group="specular IBL", tier=label)
                 for k, over, params, label in _specular_tiers()]
    # the whole default material: the paper's tiers (both defaults, SH at its bands, no window), and every other
    # diffuse tier with every specular tier
    from ..registry.parameters import BY_NAME as PARAMS
    default = f"diffuse_ibl={DIFFUSE_IBL.default},sh_bands={TIER_SH_BANDS[0]}"
    sh3 = next(d for d in _diffuse_tiers() if d[1] == default and all(PARAMS[k].default == v for k, v in d[2]))
    best = [d for d in _diffuse_tiers() if not d[1].startswith(f"diffuse_ibl={DIFFUSE_IBL.default},")]
    for dk, dover, dparams, dlabel in [sh3] + best:
        for sk, sover, sparams, slabel in _specular_tiers():
            if dk == sh3[0] and sover != f"specular_ibl={SPECULAR_IBL.default}":
                continue
            paper = dk == sh3[0]
            over = f"{dover},{sover}"
            label = f"{dlabel} + {slabel}" + (" (the paper's)" if paper else "")
            rows.append(Approx("ibl_bp_lambert" if paper else f"whole_{dk}_{sk}", "whole material under IBL",
                               label, eq(over), f"bp-lambert:{over}", "bp-lambert", f"bp-lambert:{over}", "ibl",
                               kind="ibl", render_params=dparams + sparams, group="whole material", tier=label))
    return rows


IBL = _ibl_rows() + tuple(_tier_rows())

ALL = DIRECT + IBL
BY_KEY = {a.key: a for a in ALL}


@dataclass(frozen=True)
class Target:
    key: str
    figure: str
    text: str
    numerator: str          # catalogue keys, or base_direct / base_ibl (bp-lambert in that scene)
    denominator: str
    paper_max: float
    error_key: str          # catalogue row whose error is shown beside it


# The targets, from the paper's own cost ratios (PS3, 1280x720)
TARGETS = (
    Target("fig6c", "Fig 6c", "Oren-Nayar (Eq 25) direct pass / Lambert pass", "on_eq25_shininess", "base_direct",
           1.29, "on_eq25_shininess"),
    Target("fig2a", "Fig 2", "layered approximation (Eq 3 + Eq 5) / single layer", "layer_approx", "base_direct",
           1.12, "layer_approx"),
    Target("fig2b", "Fig 2", "layered approximation / exact absorption (Eq 2 + Eq 4)", "layer_approx",
           "layer_exact", 0.70, "layer_approx"),
    Target("fig3b", "Fig 3b", "layered IBL (Eq 6-9) / single-layer IBL", "libl_linear", "base_ibl", 1.43,
           "libl_linear"),
    Target("fig11", "Fig 11", "Oren-Nayar IBL (Eq 28-29) / Lambert IBL", "on_eq28_29_sh3", "base_ibl", 1.20,
           "on_eq28_29_sh3"),
)


def timing_cases(keys=None):
    """The timed cases: one per catalogue row (its `timed` configuration in its scene; `keys` limits the rows),
    the geometry cases and the baselines, deduplicated by (compiled configuration, scene). Returns (cases,
    aliases) with aliases mapping catalogue keys and base_direct / base_ibl / geometry_direct / geometry_ibl to
    case keys."""
    from ..registry.config import parse_config
    from ..registry.parameters import BY_NAME as PARAMS
    from .timing import Case

    seen, cases = {}, []

    def add(key, label, config, scene, params=(), family="", baseline=False, geometry=False, render=()):
        # values at their declared defaults change nothing: such a case is the one without them
        ident = (parse_config(config).key(), scene, tuple((k, v) for k, v in render if PARAMS[k].default != v))
        if ident in seen:
            return seen[ident]
        seen[ident] = key
        cases.append(Case(key, label, config, scene, tuple(params), family, baseline, geometry))
        return key

    aliases = {
        "geometry_direct": add("t_geometry_direct", "geometry only (DEBUG_NORMAL)", "bp-lambert:debug_view=normal",
                               "direct", geometry=True),
        "base_direct": add("t_lambert", "bp-lambert", "bp-lambert", "direct", baseline=True),
        "geometry_ibl": add("t_geometry_ibl", "geometry only (DEBUG_NORMAL)", "bp-lambert:debug_view=normal", "ibl",
                            geometry=True),
        "base_ibl": add("t_sh3_lambert", "bp-lambert", "bp-lambert", "ibl", baseline=True),
    }
    for a in ALL:
        if keys is None or a.key in keys:
            aliases[a.key] = add(f"t_{a.key}", a.label, a.timed, a.scene, a.image_params + a.render_params, a.family,
                                 render=a.render_params)
    return cases, aliases

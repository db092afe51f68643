"""What the report compares: every approximation of Gotanda 2012 the project implements, its reference, the
parameters it is measured at, and the configuration timed for it. Equation numbers refer to
equations.md (the project's math reference, shared/docs/).

Direct-light approximations are measured on a dense direction grid (numpy float64 twins, checked against the GPU)
and on shader-ball images under real environments (Monte Carlo of the environment with each BRDF, common random
numbers). Image-based-lighting approximations are measured on shader-ball images: the renderer's output against
the Monte Carlo ground truth of the same configuration's full BRDF.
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

DIRECT = (
    Approx("on_full", "Oren-Nayar (direct)", "full ON (reference)", "ON 1994 Eq 27", _ON_REF, "",
           "bp-on-full", "direct", _sig(), _ON_IMG),
    Approx("lambert", "Oren-Nayar (direct)", "Lambert", "Eq 8 integrand", "bp-lambert:debug_view=diffuse", _ON_REF,
           "bp-lambert", "direct", _sig(), _ON_IMG),
    Approx("on_qualitative", "Oren-Nayar (direct)", "qualitative ON", "Eq 10/20",
           "bp-on-qualitative:debug_view=diffuse", _ON_REF, "bp-on-qualitative", "direct", _sig(), _ON_IMG),
    Approx("on_eq24", "Oren-Nayar (direct)", "Eq 24", "Eq 24", "bp-on-full:diffuse=on_eq24,debug_view=diffuse",
           _ON_REF, "bp-on-full:diffuse=on_eq24", "direct", _sig(), _ON_IMG),
    Approx("on_eq25", "Oren-Nayar (direct)", "Eq 25 (sigma)", "Eq 25", "bp-on-full:diffuse=on_eq25,debug_view=diffuse",
           _ON_REF, "bp-on-full:diffuse=on_eq25", "direct", _sig(), _ON_IMG),
    Approx("on_eq25_shininess", "Oren-Nayar (direct)", "Eq 25 (shininess, shipped)", "Eq 21 + Eq 25",
           "bp-oren-nayar:debug_view=diffuse", "bp-oren-nayar:diffuse=on_full,debug_view=diffuse",
           "bp-oren-nayar", "direct", _shi(), _ON_IMG),
    Approx("fon", "Oren-Nayar (direct)", "FON", "EQ.md section 5", "bp-fon:debug_view=diffuse", _ON_REF, "bp-fon",
           "direct", _sig(), _ON_IMG),
    Approx("eon", "Oren-Nayar (direct)", "EON", "EQ.md section 5", "bp-eon:debug_view=diffuse", _ON_REF, "bp-eon",
           "direct", _sig(), _ON_IMG),
    Approx("layer_exact", "layered (direct)", "Eq 2 + Eq 4 (reference)", "Eq 2, Eq 4", _LAYER_REF, "",
           "layered-bp-lambert:absorption=exact,bottom_fresnel=exact", "direct", _LAQ_GRID, _LAQ),
    Approx("abs_linear", "layered (direct)", "linear absorption", "Eq 3 (clamped)",
           "layered-bp-lambert:absorption=linear,bottom_fresnel=exact,layer_solo=bottom", _LAYER_REF,
           "layered-bp-lambert:absorption=linear,bottom_fresnel=exact", "direct", _LAQ_GRID, _LAQ),
    Approx("abs_none", "layered (direct)", "no absorption", "-",
           "layered-bp-lambert:absorption=none,bottom_fresnel=exact,layer_solo=bottom", _LAYER_REF,
           "layered-bp-lambert:absorption=none,bottom_fresnel=exact", "direct", _LAQ_GRID, _LAQ),
    Approx("fresnel_constant", "layered (direct)", "constant bottom Fresnel", "Eq 5",
           "layered-bp-lambert:absorption=exact,bottom_fresnel=constant,layer_solo=bottom", _LAYER_REF,
           "layered-bp-lambert:absorption=exact,bottom_fresnel=constant", "direct", _LAQ_GRID, _LAQ),
    Approx("layer_approx", "layered (direct)", "Eq 3 + Eq 5 (paper)", "Eq 3, Eq 5",
           "layered-bp-lambert:absorption=linear,bottom_fresnel=constant,layer_solo=bottom", _LAYER_REF,
           "layered-bp-lambert:absorption=linear,bottom_fresnel=constant", "direct", _LAQ_GRID, _LAQ),
    Approx("norm_exact", "Blinn-Phong normalisation", "exact K(s) (reference)", "Eq 1",
           "bp-lambert:debug_view=specular", "", "bp-lambert", "direct",
           tuple((("shininess", s),) for s in (1.0, 5.0, 10.0, 30.0, 100.0, 1000.0)), (("shininess", 5.0),)),
    Approx("norm_linear", "Blinn-Phong normalisation", "linear fit", "Eq 1 (0.0397436 s + 0.0856832)",
           "bp-lambert:normalization=linear,debug_view=specular", "bp-lambert:debug_view=specular",
           "bp-lambert:normalization=linear", "direct",
           tuple((("shininess", s),) for s in (1.0, 5.0, 10.0, 30.0, 100.0, 1000.0)), (("shininess", 5.0),)),
)

_LAMBERT_MC = "bp-lambert:debug_view=diffuse"
_ON_MC = "bp-oren-nayar:debug_view=diffuse"
IBL = tuple(
    [Approx(f"sh{b}_lambert", "SH diffuse IBL, Lambert", f"SH {b} bands", "RH 2001",
            f"bp-lambert:sh_bands={b},debug_view=diffuse", _LAMBERT_MC, f"bp-lambert:sh_bands={b}", "ibl",
            image_params=(), kind="ibl") for b in (2, 3, 4, 5)]
    + [Approx(f"on_{m}_sh3", "SH diffuse IBL, Oren-Nayar Eq 25", f"{label}, SH 3", eq,
              f"bp-oren-nayar:sh_diffuse={m},sh_bands=3,debug_view=diffuse", _ON_MC,
              f"bp-oren-nayar:sh_diffuse={m},sh_bands=3", "ibl", image_params=_ON_IMG, kind="ibl")
       for m, label, eq in (("none", "no adaptation", "Eq 26 unused"), ("eq28", "DC scale", "Eq 28"),
                            ("eq28_29", "DC + linear scale (shipped)", "Eq 28-29"),
                            ("eq28_29_half", "Eq 28-29, half S", "Eq 28-29 (Fig 10)"),
                            ("exact", "exact albedo DC", "Eq 26"))]
    + [Approx(f"on_eq28_29_sh{b}", "SH diffuse IBL, Oren-Nayar Eq 25", f"Eq 28-29, SH {b}", "Eq 28-29",
              f"bp-oren-nayar:sh_diffuse=eq28_29,sh_bands={b},debug_view=diffuse", _ON_MC,
              f"bp-oren-nayar:sh_diffuse=eq28_29,sh_bands={b}", "ibl", image_params=_ON_IMG, kind="ibl")
       for b in (2, 4, 5)]
    + [Approx("libl_linear", "layered IBL (bottom layer)", "Eq 6-9 + Eq 3 + Eq 5 (paper)", "Eq 6-9",
              "layered-bp-lambert:layer_solo=bottom,layered_ibl=linear,absorption=linear,bottom_fresnel=constant",
              _LAYER_REF, "layered-bp-lambert:layered_ibl=linear,absorption=linear,bottom_fresnel=constant", "ibl",
              image_params=_LAQ, kind="ibl"),
       Approx("libl_linear_fexact", "layered IBL (bottom layer)", "Eq 6-9 + Eq 3, exact Fresnel", "Eq 6-9, Eq 4",
              "layered-bp-lambert:layer_solo=bottom,layered_ibl=linear,absorption=linear,bottom_fresnel=exact",
              _LAYER_REF, "layered-bp-lambert:layered_ibl=linear,absorption=linear,bottom_fresnel=exact", "ibl",
              image_params=_LAQ, kind="ibl"),
       Approx("libl_exponential", "layered IBL (bottom layer)", "exponential forms", "EQ.md section 2 (exp)",
              "layered-bp-lambert:layer_solo=bottom,layered_ibl=exponential,absorption=exact,bottom_fresnel=exact",
              _LAYER_REF, "layered-bp-lambert:layered_ibl=exponential,absorption=exact,bottom_fresnel=exact",
              "ibl", image_params=_LAQ, kind="ibl"),
       Approx("ibl_bp_lambert", "whole material under IBL", "bp-lambert (SH 3 + AmbientBRDF)", "Eq 1, RH 2001",
              "bp-lambert", "bp-lambert", "bp-lambert", "ibl", kind="ibl")]
    + [Approx(f"ibl_{lobe}_specular", "specular IBL by lobe", label, eq,
              f"bp-lambert:specular={lobe},debug_view=specular", f"bp-lambert:specular={lobe},debug_view=specular",
              f"bp-lambert:specular={lobe}", "ibl", image_params=params, kind="ibl")
       for lobe, label, eq, params in (
           ("blinn_phong", "Blinn-Phong s = 30 (prefiltered x AmbientBRDF)", "Gotanda 2010", (("shininess", 30.0),)),
           ("ggx", "GGX r = 0.5 (prefiltered x pre-integrated)", "Walter 2007, Karis 2013", (("roughness", 0.5),)))]

)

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
    from ..config import parse_config
    from .timing import Case

    seen, cases = {}, []

    def add(key, label, config, scene, params=(), family="", baseline=False, geometry=False):
        ident = (parse_config(config).key(), scene)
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
            aliases[a.key] = add(f"t_{a.key}", a.label, a.timed, a.scene, a.image_params, a.family)
    return cases, aliases

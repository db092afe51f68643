"""Every structural choice and every model, declared once (machinery: lookdev/registry/choice.py; how to add a model:
docs/registry.md). `lookdev.registry.config.ShaderConfig` is built from `ALL_CHOICES`, in this order (the cache-key order).

Diffuse models fill the `diffuse` choice. Each declares, per operation, the GLSL call that computes it; the same
call is evaluated with the numpy twins (same function names and arguments):

    radiance(N, L, E, rho, sigma, shininess)  Lr = f_r N.L per unit irradiance (shaders/material/diffuse.glsl)
    albedo(mu, s, rho, sigma, shininess)      Eq 26 directional albedo per unit rho, the SH_DIFFUSE_EXACT DC scale
    eq28(x, rho, sigma, shininess)            Eq 28's linear DC scale f + g (1 - x), x = N.E
    bend(x, sigma, shininess)                 the view bend of the SH lookup (sh_diffuse = bent), 0 for no bend

`sigma` and `shininess` are the material's roughness pair (lookdev/shading/model.py), read by the models that
declare `roughness="sigma"` (the Oren-Nayar family; only they get the `roughness_source` and `sh_diffuse`
choices); a model with its own roughness declares it beside itself (`declares`, e.g. Burley's diffuse_roughness)
and reads it as its uniform. An Oren-Nayar model reads the one its `roughness_source` form names: the printed shininess forms of Eq 23-25, or sigma (`ROUGHNESS_SIGMA`, Eq 21 from
the shininess when roughness comes from it). `sh_diffuse` (how SH lighting adapts to the model, Eq 28-29) selects
its DC and linear-band scales the same way, from the chosen model's operations.
"""

from __future__ import annotations

from .param import Param
from .choice import Choice, Variant

MAX_LIGHTS = 8


_READS_SIGMA = "the diffuse model reads the Oren-Nayar roughness sigma (its declaration's roughness)"
_LAYERED = "the configuration is layered (layered=true)"


def _reads_sigma(cfg) -> bool:
    """Whether the chosen diffuse model declares the Oren-Nayar roughness pair (roughness="sigma")."""
    return BY_NAME["diffuse"].variant(cfg.diffuse).reads_sigma


def _layered(cfg) -> bool:
    return cfg.layered


def _lambert_at_zero_sigma(cfg, params) -> str | None:
    """Every Oren-Nayar variant is exactly Lambert at sigma = 0 (equations.md section 3)."""
    if cfg.roughness_source == "sigma" and params.get("sigma", 1.0) == 0.0:
        return "lambert"
    return None


def _no_absorption(cfg, params) -> str | None:
    """Zero coat absorption makes either law the identity (Eq 2, Eq 3)."""
    return "none" if tuple(params.get("coat_absorption", (1, 1, 1))) == (0.0, 0.0, 0.0) else None


# -- diffuse models ---------------------------------------------------------------------------------------------
_SIGMA = "ROUGHNESS_SIGMA(sigma, shininess)"


def _printed(radiance: str, coefficients: str) -> dict:
    """Forms of a model with printed shininess constants (Eq 23-25): `<fn>` / `<fn>_shininess`."""
    return {"sigma": {"fn": radiance, "r": "sigma", "ab": f"{coefficients}(sigma)"},
            "shininess": {"fn": f"{radiance}_shininess", "r": "shininess",
                          "ab": f"{coefficients}_shininess(shininess)"}}


def _oren_nayar(name, doc, cite, ops, forms=None, eq28_max_error=0.0) -> Variant:
    """An Oren-Nayar model (roughness sigma, measured against the full model); its `bend` operation reads its
    block of the pre-integrated bend table (t_bend, lookdev/shading/bent_ibl.py: one block per model declaring
    the table, in declaration order, DIFFUSE_BEND_BLOCK; sigma = ROUGHNESS_SIGMA: the printed shininess forms are
    the sigma forms at sigma^2 = 2/s). eq28_max_error: max |Eq 28 - Eq 26| per unit rho over N.E, sigma, rho
    (measured against the closed forms; the linear Eq 28 cannot follow the concave albedo)."""
    ops = {**ops, "bend": f"diffuse_bend(x, {_SIGMA})", "band2": f"diffuse_band2(x, {_SIGMA})"}
    return Variant(name, doc, cite, ops=ops, form_by="roughness_source" if forms else None, forms=forms or {},
                   compiles_to=_lambert_at_zero_sigma, family="Oren-Nayar", roughness="sigma",
                   reference="" if name == _DIFFUSE_REFERENCE else _DIFFUSE_REFERENCE,
                   bounds={"eq28": eq28_max_error}, tables={"t_bend": "lookdev.shading.bent_ibl:table"})


_DIFFUSE_REFERENCE = "on_full"   # the Oren-Nayar models (and Lambert, their sigma = 0) are measured against it


DIFFUSE_MODELS = (
    Variant("lambert", "Lambert", "equations.md section 1, Eq 8 integrand", family="Lambert",
            reference=_DIFFUSE_REFERENCE, bounds={"eq28": 0.0},
            ops={"radiance": "lambert(N, L, E, rho)", "albedo": "unit_albedo(mu, rho)",
                 "eq28": "unit_albedo(x, rho)", "bend": "no_bend(x)",
                 "band2": "no_band2(x)"}),
    _oren_nayar("on_full", "full Oren-Nayar (reference)", "Oren & Nayar 1994 Eq 27 + inter-reflection",
                {"radiance": f"on_full(N, L, E, rho, {_SIGMA})", "albedo": f"on_full_albedo(mu, rho, {_SIGMA})",
                 "eq28": f"on_full_eq28(x, rho, {_SIGMA})"}, eq28_max_error=0.049),
    _oren_nayar("on_qualitative", "qualitative Oren-Nayar", "Gotanda 2012 Eq 10 / Eq 20 (Eq 23 from shininess)",
                {"radiance": "{fn}(N, L, E, rho, {r})", "albedo": "qon_albedo(mu, s, {ab})",
                 "eq28": "qon_eq28(x, {ab})"}, _printed("on_qualitative", "on_qon_coefficients"), 0.026),
    _oren_nayar("on_eq24", "Gotanda's Eq 24", "Gotanda 2012 Eq 24",
                {"radiance": "{fn}(N, L, E, rho, {r})", "albedo": "eq24_albedo(mu, {ab})",
                 "eq28": "eq24_albedo(x, {ab})"}, _printed("on_eq24", "on_eq25_coefficients"), 0.0),
    _oren_nayar("on_eq25", "Gotanda's improved Oren-Nayar, Eq 25", "Gotanda 2012 Eq 25",
                {"radiance": "{fn}(N, L, E, rho, {r})", "albedo": "fujii_albedo(mu, s, {ab})",
                 "eq28": "fujii_eq28(x, {ab})"}, _printed("on_eq25", "on_eq25_coefficients"), 0.016),
    _oren_nayar("fon", "Fujii's improved Oren-Nayar (FON)", "equations.md section 5 (Fujii)",
                {"radiance": f"fon(N, L, E, rho, {_SIGMA})",
                 "albedo": f"fujii_albedo(mu, s, fon_coefficients({_SIGMA}))",
                 "eq28": f"fujii_eq28(x, fon_coefficients({_SIGMA}))"}, eq28_max_error=0.027),
    _oren_nayar("eon", "energy-preserving Oren-Nayar (EON, OpenPBR)", "Portsmouth, Kutz, Hill 2025",
                {"radiance": f"eon(N, L, E, rho, {_SIGMA})",
                 "albedo": f"eon_albedo(mu, s, rho, fon_coefficients({_SIGMA}))",
                 "eq28": f"eon_eq28(x, rho, fon_coefficients({_SIGMA}))"}, eq28_max_error=0.027),
    Variant("burley", "Burley's diffuse (Disney): retro-reflection with roughness", "Burley 2012, section 5.3",
            declares=(Param("diffuse_roughness", "float", 0.5, 0.0, 1.0,
                            "Burley's diffuse roughness r (diffuse = burley): F_D90 = 0.5 + 2 r cos^2(theta_d)"),),
            glsl="material/burley.glsl", twin="lookdev.shading.burley", family="Burley",
            roughness="diffuse_roughness", bounds={"eq28": 0.27},   # measured 0.261 (r = 1, grazing)
            ops={"radiance": "burley(N, L, E, rho, u_diffuse_roughness)",
                 "albedo": "burley_albedo(mu, rho, u_diffuse_roughness)",
                 "eq28": "burley_eq28(x, rho, u_diffuse_roughness)", "bend": "no_bend(x)",
                 "band2": "no_band2(x)"},
            tables={"t_burley_albedo": "lookdev.shading.burley:albedo_table"}),
)
_DIFFUSE_SOURCES = dict(glsl_sources=("material/diffuse.glsl", "material/bent_ibl.glsl"),
                        twin_modules=("lookdev.shading.diffuse", "lookdev.shading.diffuse_ibl",
                                      "lookdev.shading.bent_ibl"))

def bent_models() -> tuple[str, ...]:
    """The diffuse models with a block in the bend table (they declare t_bend), in declaration order: the block
    index DIFFUSE_BEND_BLOCK of each (lookdev/shading/bent_ibl.py stacks the table in this order)."""
    return tuple(v.name for v in BY_NAME["diffuse"].values if "t_bend" in v.tables)


def _diffuse_defines(value: str) -> dict:
    """the chosen model's block of the bend table (DIFFUSE_BEND_BLOCK, -1 for none) and whether it reads the
    Oren-Nayar roughness pair (DIFFUSE_READS_SIGMA, material_diffuse_roughness)."""
    bent = bent_models()
    return {"DIFFUSE_BEND_BLOCK": str(bent.index(value) if value in bent else -1),
            "DIFFUSE_READS_SIGMA": str(int(BY_NAME["diffuse"].variant(value).reads_sigma))}


DIFFUSE = Choice(
    "diffuse", "enum", "lambert", "diffuse model: Lambert, an Oren-Nayar variant, or another declared model",
    "DIFFUSE", values=DIFFUSE_MODELS, extra_defines=_diffuse_defines,
    ops={"radiance": ("N", "L", "E", "rho", "sigma", "shininess"),
         "albedo": ("mu", "s", "rho", "sigma", "shininess"),
         "eq28": ("x", "rho", "sigma", "shininess"),
         "bend": ("x", "sigma", "shininess"), "band2": ("x", "sigma", "shininess")},
    **_DIFFUSE_SOURCES)

ROUGHNESS_SOURCE = Choice(
    "roughness_source", "enum", "sigma", "Oren-Nayar roughness from sigma or from the Blinn-Phong shininess (Eq 21)",
    "ROUGHNESS_FROM",
    values=(Variant("sigma", "sigma itself", params=("sigma",), ops={"sigma": "sigma"}),
            Variant("shininess", "sigma = sqrt(2/s)", "Gotanda 2012 Eq 21", params=("shininess",),
                    ops={"sigma": "diffuse_sigma_from_shininess(shininess)"})),
    applies=_reads_sigma, when=_READS_SIGMA, ops={"sigma": ("sigma", "shininess")}, macro="ROUGHNESS",
    **_DIFFUSE_SOURCES)

NORMALIZATION = Choice(
    "normalization", "enum", "exact", "Blinn-Phong normalisation: exact or the linear fit", "NORMALIZATION",
    values=(Variant("exact", "K(s) = (s+2)/(4 pi (2 - 2^(-s/2)))", "Gotanda 2010, Eq 1",
                    ops={"norm": "bp_norm_exact(shininess)"}),
            Variant("linear", "0.0397436 s + 0.0856832", "Gotanda 2010/2012, Eq 1",
                    ops={"norm": "bp_norm_linear(shininess)"})),
    ops={"norm": ("shininess",)},
    glsl_sources=("material/specular.glsl",), twin_modules=("lookdev.shading.specular",))

LAYERED = Choice(
    "layered", "bool", False, "dual-layer coat over the single-layer material (Gotanda 2012 section 2)", "LAYERED",
    reads=lambda on, cfg: ("coat_ior", "base_ior", "coat_shininess") if on else ())

# -- the coat (shaders/material/layered.glsl, lookdev/shading/layered.py) ---------------------------------------
# absorption, per operation: direct(alpha, n_dot_l, n_dot_e, n1) the factor Ab of one light path; mirror and
# lambert(alpha, ne, n1) its IBL forms for the bottom specular and diffuse (chosen by layered_ibl), ne >= EPS.
_LAYER_SOURCES = dict(glsl_sources=("material/layered.glsl", "material/coat_ibl.glsl"),
                      twin_modules=("lookdev.shading.layered", "lookdev.shading.coat_ibl"))
_IBL_ABSORPTION = {"mirror": "LAYERED_IBL_MIRROR(alpha, ne, n1)", "lambert": "LAYERED_IBL_LAMBERT(alpha, ne, n1)"}
ABSORPTION = Choice(
    "absorption", "enum", "exact", "absorption law of the coat (Eq 2 exact, Eq 3 linear, or none)", "ABSORPTION",
    values=(Variant("none", "no absorption", ops={"direct": "no_absorption(n_dot_l)", "mirror": "no_absorption(ne)",
                                                  "lambert": "no_absorption(ne)"}),
            Variant("exact", "Eq 2", "Gotanda 2012 Eq 2", params=("coat_absorption",), compiles_to=_no_absorption,
                    ops={"direct": "absorption_exact(alpha, n_dot_l, n_dot_e, n1)", **_IBL_ABSORPTION}),
            Variant("linear", "Eq 3", "Gotanda 2012 Eq 3", params=("coat_absorption",), compiles_to=_no_absorption,
                    ops={"direct": "absorption_linear(alpha, n_dot_l, n_dot_e, n1)", **_IBL_ABSORPTION})),
    applies=_layered, when=_LAYERED,
    ops={"direct": ("alpha", "n_dot_l", "n_dot_e", "n1"), "mirror": ("alpha", "ne", "n1"),
         "lambert": ("alpha", "ne", "n1")}, **_LAYER_SOURCES)

# bottom Fresnel, per operation: direct(n1, n2, n_dot_l, n_dot_e, l_dot_h) F_b of one light; mirror(n1, n2, ne) its
# IBL form (N.L = N.E); transmission(n1, n_dot_l, n_dot_e) and ibl_transmission(n1, ne) the top's T_d.
BOTTOM_FRESNEL = Choice(
    "bottom_fresnel", "enum", "exact", "Fresnel at the bottom interface (Eq 4-5 exact, or constant)", "BOTTOM_FRESNEL",
    values=(Variant("exact", "Eq 4", "Gotanda 2012 Eq 4",
                    ops={"direct": "bottom_fresnel_exact(n1, n2, n_dot_l, n_dot_e, l_dot_h)",
                         "mirror": "bottom_fresnel_mirror(n1, n2, ne)",
                         "transmission": "top_transmission_exact(n1, n_dot_l, n_dot_e)",
                         "ibl_transmission": "ibl_top_transmission_exact(n1, ne)"}),
            Variant("constant", "Eq 5", "Gotanda 2012 Eq 5",
                    ops={"direct": "bottom_fresnel_constant(n1, n2)", "mirror": "bottom_fresnel_constant(n1, n2)",
                         "transmission": "top_transmission_constant(n1)",
                         "ibl_transmission": "top_transmission_constant(n1)"})),
    applies=_layered, when=_LAYERED,
    ops={"direct": ("n1", "n2", "n_dot_l", "n_dot_e", "l_dot_h"), "mirror": ("n1", "n2", "ne"),
         "transmission": ("n1", "n_dot_l", "n_dot_e"), "ibl_transmission": ("n1", "ne")}, **_LAYER_SOURCES)

# layer solo: the (diffuse, specular) parts shown from the layered terms (top, bottom_diffuse, bottom_specular)
_TERMS = "top, bottom_diffuse, bottom_specular"
LAYER_SOLO = Choice(
    "layer_solo", "enum", "both", "show both layers, or the top or bottom layer alone", "LAYER",
    values=(Variant("both", "both layers",
                    ops={"diffuse": "layer_term(bottom_diffuse)", "specular": "layer_sum(top, bottom_specular)"}),
            Variant("top", "the coat alone", ops={"diffuse": "layer_zero(top)", "specular": "layer_term(top)"}),
            Variant("bottom", "the bottom alone",
                    ops={"diffuse": "layer_term(bottom_diffuse)", "specular": "layer_term(bottom_specular)"})),
    applies=_layered, when=_LAYERED,
    ops={"diffuse": tuple(_TERMS.split(", ")), "specular": tuple(_TERMS.split(", "))}, **_LAYER_SOURCES)

def _drop_vanishing_bands(cfg, params) -> int:
    """Leave out a last band whose transfer vanishes: the clamped-cosine constant A_3 is 0 (Ramamoorthi and
    Hanrahan 2001, Eq 8-9), and no SH adaptation scales bands above 1 (sh_diffuse), so 4 bands light exactly as
    3 (and cost 11% more)."""
    from ..environment.sh import a_hat

    bands = cfg.sh_bands
    while bands > 2 and a_hat(bands - 1) == 0.0:
        bands -= 1
    return bands


SH_BANDS = Choice(
    "sh_bands", "int", 3, "spherical-harmonic bands of the diffuse environment lighting", "SH_BANDS", lo=2, hi=5,
    extra_defines=lambda bands: {"SH_COEFFS": str(bands * bands)}, specialise=_drop_vanishing_bands)

_NO_BEND = {"bend": "no_bend(x)", "band2": "no_band2(x)"}
SH_DIFFUSE = Choice(
    "sh_diffuse", "enum", "none", "SH diffuse irradiance for Oren-Nayar (Eq 28 / 28+29 / ...)", "SH_DIFFUSE",
    values=(
        Variant("none", "Lambert's irradiance",
                ops={"dc": "unit_albedo(x, rho)", "linear": "unit_scale(x)", **_NO_BEND}),
        Variant("eq28", "DC band scaled by Eq 28", "Gotanda 2012 Eq 28",
                ops={"dc": "DIFFUSE_EQ28(x, rho, sigma, shininess)", "linear": "unit_scale(x)", **_NO_BEND}),
        Variant("eq28_29", "Eq 28 and the linear band scaled by Eq 29", "Gotanda 2012 Eq 28-29",
                ops={"dc": "DIFFUSE_EQ28(x, rho, sigma, shininess)",
                     "linear": f"diffuse_eq29_scale({_SIGMA}, x, false)", **_NO_BEND}),
        Variant("eq28_29_half", "Eq 28 and half-strength Eq 29", "Gotanda 2012 Eq 28-29, Figure 10",
                ops={"dc": "DIFFUSE_EQ28(x, rho, sigma, shininess)",
                     "linear": f"diffuse_eq29_scale({_SIGMA}, x, true)", **_NO_BEND}),
        Variant("exact", "DC band scaled by the exact Eq 26 albedo", "Gotanda 2012 Eq 26",
                ops={"dc": "DIFFUSE_ALBEDO(x, s, rho, sigma, shininess)", "linear": "unit_scale(x)", **_NO_BEND}),
        Variant("bent", "the exact Eq 26 albedo times the irradiance along the view-bent normal (the model's "
                "first moment, a pre-integrated table per model), plus its lobe's SH band 2 beyond a cosine's",
                "Gotanda 2012 Eq 26; Ramamoorthi and Hanrahan 2001; lookdev/shading/bent_ibl.py",
                ops={"dc": "DIFFUSE_ALBEDO(x, s, rho, sigma, shininess)", "linear": "unit_scale(x)",
                     "bend": "DIFFUSE_BEND(x, sigma, shininess)", "band2": "DIFFUSE_BAND2(x, sigma, shininess)"}),
    ),
    applies=_reads_sigma, when=_READS_SIGMA,
    ops={"dc": ("x", "s", "rho", "sigma", "shininess"), "linear": ("x", "sigma", "shininess"),
         "bend": ("x", "sigma", "shininess"), "band2": ("x", "sigma", "shininess")}, **_DIFFUSE_SOURCES)

# the IBL absorption of the bottom specular (mirror) and diffuse (lambert) when the coat absorbs (ABSORPTION_*)
LAYERED_IBL = Choice(
    "layered_ibl", "enum", "exponential", "image-based lighting through the coat", "LAYERED_IBL",
    values=(Variant("linear", "Eq 6-9 as printed", "Gotanda 2012 Eq 6-9",
                    ops={"mirror": "ibl_absorption_mirror_linear(alpha, ne, n1)",
                         "lambert": "ibl_absorption_lambert_linear(alpha, ne, n1)"}),
            Variant("exponential", "the exponential forms", "equations.md section 2",
                    ops={"mirror": "ibl_absorption_mirror_exponential(alpha, ne)",
                         "lambert": "ibl_absorption_lambert_exponential(alpha, ne)"}),
            Variant("refracted", "refracted paths both ways, the T-weighted mean absorption of the incident light",
                    "Gotanda 2012 Eq 2, Eq 4 under IBL; lookdev/shading/coat_ibl.py",
                    ops={"mirror": "ibl_absorption_mirror_refracted(alpha, ne, n1)",
                         "lambert": "ibl_absorption_lambert_refracted(alpha, ne, n1)"})),
    applies=_layered, when=_LAYERED, ops={"mirror": ("alpha", "ne", "n1"), "lambert": ("alpha", "ne", "n1")},
    **_LAYER_SOURCES)

# Values that bring another choice with them where it applies, unless the same change sets it too
# (config.with_choices: the command line's overrides, a viewer lane's combo): the refracted layered IBL reads an
# Oren-Nayar bottom's diffuse IBL along its bent normal; with the paper's Eq 28-29 it is worse than the default
# layered IBL on three of five environments (docs/ibl_tiers.md, "Layered materials").
COMPANIONS = {("layered_ibl", "refracted"): (("sh_diffuse", "bent"),)}

# the debug views: which part of the material the image shows (the normal and N.E views replace the material's
# output in shaders/render/surface.frag, so the material's view is the sum there)
_SUM, _PART = "view_sum(diffuse_part, specular_part)", "view_part({})"
DEBUG_VIEW = Choice(
    "debug_view", "enum", "none",
    "debug views: normal (the mapped normal with a normal map), N.E, diffuse only, specular only, texture "
    "coordinates, the normal map's tangent, the first mapped parameter's value", "DEBUG",
    values=tuple(Variant(n, d, ops={"view": view}) for n, d, view in (
        ("none", "the shaded image", _SUM), ("normal", "the normal", _SUM), ("n_dot_e", "N.E", _SUM),
        ("diffuse", "the diffuse part alone", _PART.format("diffuse_part")),
        ("specular", "the specular part alone", _PART.format("specular_part")),
        ("uv", "the texture coordinates (fract u, fract v)", _SUM),
        ("tangent", "the tangent of the tangent frame", _SUM),
        ("mapped_value", "the first mapped parameter's value", _SUM))),
    ops={"view": ("diffuse_part", "specular_part")},
    glsl_sources=("material/view.glsl",), twin_modules=("lookdev.shading.view",))

# -- specular lobes ---------------------------------------------------------------------------------------------
# The single-layer specular (Eq 1's k-weighted lobe) and its image-based lighting, per operation:
#   radiance(N, L, E, f0)   f_spec N.L per unit irradiance of one directional light
#   ambient(NE, f0)         the lobe pre-integrated under constant radiance (the AmbientBRDF of Gotanda 2010)
#   env(R)                  the prefiltered environment along the reflection vector R for this lobe
#   power(NE)               the Phong power of the prefiltered chain the lobe reads (env's second argument)
#   table(NE)               (A, B) of `ambient` (F0 A + B), for the split sums per Fresnel term
#   tap_a(NE), tap_b(NE)    the tapped split sum's (delta_1..3, q) per Fresnel term (lookdev/shading/lobe_taps.py)
#   fit(NE)                 the fitted split sum's (delta_A, q_A, delta_B, q_B) (lookdev/shading/lobe_fit.py)
#   sample_h(u)             cos of a half vector drawn from the lobe's distribution: its inverse CDF
#   pdf_h(cos_h, sin2_h)    that half vector's pdf p_h (p_L = p_h / (4 E.h))
#   weight(nl, ne, eh, cos_h)  f N.L / p_L without the Fresnel term, up to a constant
#   widen(k2)               the lobe's roughness parameter widened by a kernel roughness^2 k2 (specular_aa)
# (radiance from the environment: ambient x env, the split of Gotanda 2010 / equations.md section 1; every
# specular_ibl technique is one ladder over these, shaders/material/specular_ibl.glsl). Templates read the lobe's
# parameters as uniforms `u_<param>`; `env_specular` is the environment lookup the caller supplies.
_LOBE_SOURCES = dict(glsl_sources=("material/specular.glsl", "material/ambient_brdf.glsl", "material/ggx.glsl",
                                   "material/specular_aa.glsl"),
                     twin_modules=("lookdev.shading.specular", "lookdev.shading.ambient_brdf", "lookdev.shading.ggx",
                                   "lookdev.shading.specular_aa"),
                     supplied=("env_specular",))
SPECULAR_LOBES = (
    Variant("blinn_phong", "physically based Blinn-Phong (the paper's)", "Gotanda 2010, Eq 1", params=("shininess",),
            family="Blinn-Phong", roughness="shininess", glsl="material/bp_ibl.glsl", twin="lookdev.shading.bp_ibl",
            ops={"radiance": "specular_radiance(N, L, E, f0, u_shininess)",
                 "ambient": "ambient_specular(NE, u_shininess, f0)",
                 "env": "env_specular(R, u_shininess)",
                 "power": "bp_prefilter_power(NE, u_shininess)", "table": "bp_brdf(NE, u_shininess)",
                 "tap_a": "bp_tap_a(NE, u_shininess)", "tap_b": "bp_tap_b(NE, u_shininess)",
                 "fit": "bp_fit(NE, u_shininess)", "sample_h": "bp_sample_h(u, u_shininess)",
                 "pdf_h": "bp_pdf_h(cos_h, sin2_h, u_shininess)", "weight": "bp_sample_weight(nl, ne, eh)",
                 "widen": "bp_widen_shininess(u_shininess, k2)"},
            tables={"t_ambient_brdf": "lookdev.shading.ambient_brdf:table",
                    "t_lobe_taps_bp_a": "lookdev.shading.lobe_taps:bp_taps_a",
                    "t_lobe_taps_bp_b": "lookdev.shading.lobe_taps:bp_taps_b",
                    "t_lobe_fit_bp": "lookdev.shading.lobe_fit:bp_fit_table"}),
    Variant("ggx", "GGX: Trowbridge-Reitz, Smith height-correlated, Schlick", "Walter et al. 2007; Heitz 2014",
            params=("roughness",), family="GGX", roughness="roughness",
            ops={"radiance": "ggx_radiance(N, L, E, f0, u_roughness)",
                 "ambient": "ggx_ambient(NE, u_roughness, f0)",
                 "env": "env_specular(R, ggx_bp_power(u_roughness))",
                 "power": "ggx_prefilter_power(NE, u_roughness)", "table": "ggx_brdf(NE, u_roughness)",
                 "tap_a": "ggx_tap_a(NE, u_roughness)", "tap_b": "ggx_tap_b(NE, u_roughness)",
                 "fit": "ggx_fit(NE, u_roughness)", "sample_h": "ggx_sample_h(u, u_roughness)",
                 "pdf_h": "ggx_pdf_h(cos_h, sin2_h, u_roughness)",
                 "weight": "ggx_sample_weight(nl, ne, eh, cos_h, u_roughness)",
                 "widen": "alpha_widen_roughness(u_roughness, k2)"},
            tables={"t_ggx_brdf": "lookdev.shading.ggx:ggx_table",
                    "t_lobe_taps_ggx_a": "lookdev.shading.lobe_taps:ggx_taps_a",
                    "t_lobe_taps_ggx_b": "lookdev.shading.lobe_taps:ggx_taps_b",
                    "t_lobe_fit_ggx": "lookdev.shading.lobe_fit:ggx_fit_table"}),
    Variant("beckmann", "Beckmann: Smith separable masking-shadowing (rational G1), Schlick",
            "Walter et al. 2007, Eq 25 and Eq 27", params=("roughness",), family="Beckmann", roughness="roughness",
            glsl="material/beckmann.glsl", twin="lookdev.shading.beckmann",
            ops={"radiance": "beckmann_radiance(N, L, E, f0, u_roughness)",
                 "ambient": "beckmann_ambient(NE, u_roughness, f0)",
                 "env": "env_specular(R, beckmann_bp_power(u_roughness))",
                 "power": "beckmann_prefilter_power(NE, u_roughness)", "table": "beckmann_brdf(NE, u_roughness)",
                 "tap_a": "beckmann_tap_a(NE, u_roughness)", "tap_b": "beckmann_tap_b(NE, u_roughness)",
                 "fit": "beckmann_fit(NE, u_roughness)", "sample_h": "beckmann_sample_h(u, u_roughness)",
                 "pdf_h": "beckmann_pdf_h(cos_h, sin2_h, u_roughness)",
                 "weight": "beckmann_sample_weight(nl, ne, eh, cos_h, u_roughness)",
                 "widen": "alpha_widen_roughness(u_roughness, k2)"},
            tables={"t_beckmann_brdf": "lookdev.shading.beckmann:beckmann_table",
                    "t_lobe_taps_beckmann_a": "lookdev.shading.beckmann:beckmann_taps_a",
                    "t_lobe_taps_beckmann_b": "lookdev.shading.beckmann:beckmann_taps_b",
                    "t_lobe_fit_beckmann": "lookdev.shading.beckmann:beckmann_fit_table"}),
)


def _single_specular(cfg) -> bool:
    return cfg.has_specular and not cfg.layered


SPECULAR = Choice(
    "specular", "enum", "blinn_phong", "specular lobe of the single-layer material", "SPECULAR", values=SPECULAR_LOBES,
    applies=_single_specular, when="the material is single-layer with a specular term",
    ops={"radiance": ("N", "L", "E", "f0"), "ambient": ("NE", "f0"), "env": ("R",), "power": ("NE",),
         "table": ("NE",), "tap_a": ("NE",), "tap_b": ("NE",), "fit": ("NE",), "sample_h": ("u",),
         "pdf_h": ("cos_h", "sin2_h"), "weight": ("nl", "ne", "eh", "cos_h"), "widen": ("k2",)}, macro="LOBE",
    **_LOBE_SOURCES)

DIFFUSE_IBL = Choice(
    "diffuse_ibl", "enum", "sh", "diffuse image-based lighting: SH irradiance or the exact irradiance table",
    "DIFFUSE_IBL",
    values=(Variant("sh", "the environment's SH projection (sh_bands bands), optionally windowed (sh_window)",
                    "Ramamoorthi and Hanrahan 2001; Sloan 2017", params=("sh_window",)),
            Variant("irradiance_map", "a 64x32 table of the exact cosine convolution, built when the environment "
                    "loads; an Oren-Nayar model's DC scale (sh_diffuse) multiplies the whole irradiance",
                    "Ramamoorthi and Hanrahan 2001, Eq 1 without truncation")),
    applies=lambda cfg: cfg.has_env, when="the scene has an environment")

def _specular_ibl_applies(cfg) -> bool:
    """An environment and a lobe to light: the single-layer specular, or a layered material's coat and bottom
    lobes, each through the one ladder (shaders/material/coat_lobes.glsl, lookdev/shading/coat_lobes.py)."""
    return cfg.has_env and (cfg.has_specular or cfg.layered)


_SPECULAR_IBL_WHEN = "the scene has an environment and the material a specular lobe (single-layer or the coat)"

SPECULAR_IBL = Choice(
    "specular_ibl", "enum", "split_sum_classic",
    "specular image-based lighting: the split sum (the paper's by default), or filtered importance sampling of "
    "the lobe", "SPECULAR_IBL",
    values=(Variant("split_sum", "the split sum per Fresnel term as three reads along the plane of incidence, each at "
                    "the level of the lobe's width across it: the stretched grazing lobe as an anisotropic footprint "
                    "(six lookups; lookdev/shading/lobe_taps.py)",
                    "Gotanda 2010; Schilling et al. 1996 and McCormack et al. 1999 (footprint assembly)"),
            Variant("split_sum_classic", "AmbientBRDF x the prefiltered chain along R (one lookup)", "Gotanda 2010"),
            Variant("split_sum_dominant", "the split sum read along the lobe's dominant direction (R bent to N)",
                    "Lagarde and de Rousiers 2014, Listing 22"),
            Variant("split_sum_fitted", "the split sum per Fresnel term, each read along its lobe's mean direction "
                    "at the level of its spread (two lookups; lookdev/shading/lobe_fit.py)",
                    "Gotanda 2010; Lagarde and de Rousiers 2014 (dominant direction)"),
            Variant("importance", "ibl_samples samples of the lobe (Eq 1 or GGX) and as many of the environment "
                    "by luminance, combined by MIS, each the sharp environment's texel",
                    "Veach 1997 ch. 9 (MIS, power heuristic); Pharr, Jakob and Humphreys 2023, PBRT 4 sec. 12.5; "
                    "Walter et al. 2007 Eq 35", params=("ibl_samples",))),
    applies=_specular_ibl_applies, when=_SPECULAR_IBL_WHEN)

ENV_LIGHTS = Choice(
    "env_lights", "bool", False,
    "the environment's texels that carry a large share of the sharpest lobe in use (a sun, lamps) as exact lights "
    "with the full BRDF, the specular IBL of the rest (lookdev/environment/lights.py)", "ENV_LIGHTS",
    applies=_specular_ibl_applies, when=_SPECULAR_IBL_WHEN)

def _specular_aa_defines(value: str) -> dict:
    """The filter's constants, declared once in lookdev/registry/constants.py and read at each call:
    SPECULAR_AA_SCREEN_VARIANCE, the pixel filter's sigma^2, and SPECULAR_AA_KAPPA, the kernel's clamp."""
    from . import constants

    return {"SPECULAR_AA_SCREEN_VARIANCE": repr(constants.SPECULAR_AA_SCREEN_VARIANCE),
            "SPECULAR_AA_KAPPA": repr(constants.SPECULAR_AA_KAPPA)}


SPECULAR_AA = Choice(
    "specular_aa", "enum", "none",
    "specular anti-aliasing: widen the lobe by the screen-space variance of the (normal-mapped) shading normal",
    "SPECULAR_AA",
    values=(Variant("none", "the lobe as its parameters say"),
            Variant("geometric", "alpha^2 + min(2 sigma^2 (|dN/dx|^2 + |dN/dy|^2), kappa), for Eq 1 through "
                    "alpha^2 = 2/(s+2); direct lights and every specular IBL tier (shaders/material/specular_aa.glsl)",
                    "Tokuyoshi and Kaplanyan 2019; Kaplanyan, Hill, Patney and Lefohn 2016")),
    applies=_single_specular, when="the material is single-layer with a specular term",
    extra_defines=_specular_aa_defines)

# scene features: derived by ShaderConfig.specialise from what the scene holds
HAS_ENV = Choice("has_env", "bool", True, "an environment lights the scene (SH diffuse + prefiltered specular)",
                 "HAS_ENV", derived=True,
                 reads=lambda on, cfg: ("env_rotation", "env_intensity", "background_blur") if on else ())
LIGHT_COUNT = Choice("light_count", "int", 1, "directional lights in the scene", "LIGHT_COUNT", lo=0, hi=MAX_LIGHTS,
                     derived=True,
                     reads=lambda n, cfg: ("light_intensity", "light_color") if n else ())
HAS_SPECULAR = Choice(
    "has_specular", "bool", True, "the single-layer or bottom specular term exists", "HAS_SPECULAR", derived=True,
    # the layered bottom lobe is Blinn-Phong (shininess); a single-layer lobe declares its own parameters (SPECULAR)
    reads=lambda on, cfg: ("specular_scale",) + (("shininess",) if cfg.layered else ("f0",)) if on else (),
    # specular_scale = 0 is the only exact no-op: with Schlick, F0 = 0 still reflects at grazing angles
    specialise=lambda cfg, p: cfg.has_specular and (cfg.layered or p.get("specular_scale", 1.0) != 0.0))

# the parameters read from texture maps, and "normal" for a normal map (lookdev/maps/spec.py); the renderer declares
# their samplers (lookdev/maps.glsl_declarations)
MAPS = Choice("maps", "names", (), "parameters read from texture maps, and the normal map", "MAPS", derived=True,
              reads=lambda names, cfg: ("normal_strength",) if "normal" in names else (),
              extra_defines=lambda names: {"NORMAL_MAP": str(int("normal" in names))})

ALL_CHOICES = (DIFFUSE, ROUGHNESS_SOURCE, NORMALIZATION, LAYERED, ABSORPTION, BOTTOM_FRESNEL, LAYER_SOLO, SH_BANDS,
               SH_DIFFUSE, LAYERED_IBL, DIFFUSE_IBL, SPECULAR_IBL, ENV_LIGHTS, SPECULAR_AA, DEBUG_VIEW, HAS_ENV,
               LIGHT_COUNT, HAS_SPECULAR, SPECULAR, MAPS)
BY_NAME = {c.name: c for c in ALL_CHOICES}


def model_sources() -> tuple[str, ...]:
    """The GLSL files the values declare as their own (`Variant.glsl`), in declaration order: the generated
    `material/models.glsl` includes them (shaders/material/diffuse.glsl, before the dispatchers)."""
    return tuple(dict.fromkeys(v.glsl for c in BY_NAME.values() for v in c.values if v.glsl))


def model_params() -> tuple:
    """The parameter declarations the values make beside themselves (`Variant.declares`), in declaration order."""
    out = {}
    for c in ALL_CHOICES:
        for v in c.values:
            for p in v.declares:
                if out.setdefault(p.name, p) != p:
                    raise ValueError(f"parameter {p.name} is declared twice, differently ({v.name})")
    return tuple(out.values())
# parameters every program reads, whatever its choices
ALWAYS_READ = ("base_color", "exposure")

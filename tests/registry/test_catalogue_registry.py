"""The report's catalogue rows that enumerate models and choices come from the registry (lookdev/registry/models.py):
every declared value has its row, and the rows' keys and configurations stay those the report has published."""

from lookdev.registry.models import ABSORPTION, BOTTOM_FRESNEL, DIFFUSE, NORMALIZATION, SH_BANDS, SH_DIFFUSE, SPECULAR
from lookdev.registry.named_config import NamedConfig
from lookdev.report import catalogue

PUBLISHED = [  # docs/report.md's rows, in order
    "on_full", "lambert", "on_qualitative", "on_eq24", "on_eq25", "on_eq25_shininess", "fon", "eon",
    "layer_exact", "abs_linear", "abs_none", "fresnel_constant", "layer_approx", "norm_exact", "norm_linear",
    "sh2_lambert", "sh3_lambert", "sh4_lambert", "sh5_lambert", "on_none_sh3", "on_eq28_sh3", "on_eq28_29_sh3",
    "on_eq28_29_half_sh3", "on_exact_sh3", "on_bent_sh3", "on_eq28_29_sh2", "on_eq28_29_sh4", "on_eq28_29_sh5",
    "on_exact_irradiance_map", "on_bent_irradiance_map", "libl_linear",
    "libl_linear_fexact", "libl_exponential", "libl_refracted_sh3", "libl_refracted", "ibl_blinn_phong_specular",
    "ibl_ggx_specular"]
# then the IBL tier rows (their keys derive from the registry), the paper's whole material among them


def test_every_declared_value_has_its_row():
    keys = set(catalogue.BY_KEY)
    assert {v.name for v in DIFFUSE.values} <= keys
    assert {f"abs_{v.name}" for v in ABSORPTION.values if v.name != "exact"} <= keys
    assert {f"fresnel_{v.name}" for v in BOTTOM_FRESNEL.values if v.name != "exact"} <= keys
    assert {f"norm_{v.name}" for v in NORMALIZATION.values} <= keys
    assert {f"on_{v.name}_sh3" for v in SH_DIFFUSE.values} <= keys
    assert {f"sh{b}_lambert" for b in range(SH_BANDS.lo, SH_BANDS.hi + 1)} <= keys
    assert {f"ibl_{v.name}_specular" for v in SPECULAR.values} <= keys


def test_rows_measure_the_value_they_name():
    for v in DIFFUSE.values:
        row = catalogue.BY_KEY[v.name]
        measured = NamedConfig.parse(row.config).cfg
        assert measured.diffuse == v.name and measured.debug_view == "diffuse"
        assert NamedConfig.parse(row.timed).cfg == measured.__class__(**{**measured.to_dict(), "debug_view": "none"})
        assert row.label == v.doc and row.equation == v.cite
    for v in SPECULAR.values:
        row = catalogue.BY_KEY[f"ibl_{v.name}_specular"]
        assert NamedConfig.parse(row.timed).cfg.specular == v.name
        assert {name for name, _ in row.image_params} == set(v.params)


def test_keys_and_configurations_are_the_published_ones():
    keys = [a.key for a in catalogue.ALL]
    # the published rows keep their order; a model declared since has its rows among them (before the tiers)
    assert [k for k in keys if k in PUBLISHED] == PUBLISHED
    rows = [k for k in keys if not catalogue.BY_KEY[k].group]
    newer = [k for k in rows if k not in PUBLISHED]
    declared = {v.name for v in DIFFUSE.values} | {f"ibl_{v.name}_specular" for v in SPECULAR.values}
    # and the whole layered material's rows (the presets under the paper's and the best tiers), after the bottom's
    whole = [k for k in keys if catalogue.BY_KEY[k].family == "layered IBL (whole material)"]
    assert whole == [f"lwhole_{m}_{t}" for m in ("lacquer", "skin") for t in ("paper", "best")]
    assert keys.index(whole[0]) == keys.index("libl_refracted") + 1
    assert set(newer) <= declared | set(whole), newer
    assert keys[:len(rows)] == rows and "ibl_bp_lambert" in keys      # then the IBL tier rows
    named = {a.key: a.timed for a in catalogue.ALL}
    assert named["fon"] == "bp-fon" and named["lambert"] == "bp-lambert"
    assert named["on_eq24"] == "bp-on-full:diffuse=on_eq24"
    assert catalogue.BY_KEY["abs_linear"].config == \
        "layered-bp-lambert:absorption=linear,bottom_fresnel=exact,layer_solo=bottom"


def test_every_ibl_tier_has_its_rows():
    """Each value of diffuse_ibl and specular_ibl (and each measured ibl_samples / sh_window) is a row of its group;
    the specular tiers at every shininess of TIER_SHININESS; the whole material for the paper's tiers and every
    other diffuse tier with every specular one. A value read only by the approximation is a render parameter,
    so the tiers of one family share one Monte Carlo reference."""
    from lookdev.registry.models import DIFFUSE_IBL, SPECULAR_IBL

    rows = [a for a in catalogue.ALL if a.group]
    by_group = {g: [a for a in rows if a.group == g] for g in catalogue.GROUPS}
    diffuse = {NamedConfig.parse(a.config).cfg.diffuse_ibl for a in by_group["diffuse IBL"]}
    assert diffuse == {v.name for v in DIFFUSE_IBL.values}
    windows = {dict(a.render_params).get("sh_window") for a in by_group["diffuse IBL"]}
    assert set(catalogue.TIER_VALUES["sh_window"]) <= windows
    for s in catalogue.TIER_SHININESS:
        family = [a for a in by_group["specular IBL"] if dict(a.image_params) == {"shininess": s}]
        assert {NamedConfig.parse(a.config).cfg.specular_ibl for a in family} == {v.name for v in SPECULAR_IBL.values}
        samples = {dict(a.render_params).get("ibl_samples") for a in family}
        assert set(catalogue.TIER_VALUES["ibl_samples"]) <= samples
        assert len({(a.reference, a.image_params) for a in family}) == 1 and len({a.family for a in family}) == 1
    configs = [NamedConfig.parse(a.config).cfg for a in by_group["whole material"]]
    whole = {(c.diffuse_ibl, c.specular_ibl) for c in configs}
    assert (DIFFUSE_IBL.default, SPECULAR_IBL.default) in whole
    others = [v.name for v in DIFFUSE_IBL.values if v.name != DIFFUSE_IBL.default]
    assert {(d, v.name) for d in others for v in SPECULAR_IBL.values} <= whole
    assert all(a.reference == "bp-lambert" and a.tier for a in by_group["whole material"])
    assert catalogue.BY_KEY["ibl_bp_lambert"].group == "whole material"


def test_a_new_tier_value_gets_rows_without_editing_the_catalogue(monkeypatch):
    from dataclasses import replace

    from lookdev.registry import models
    from lookdev.registry.choice import Variant

    extra = Variant("brand_new", "a tier declared only in the registry", "Someone 2031", params=("ibl_samples",))
    monkeypatch.setattr(models, "SPECULAR_IBL", replace(models.SPECULAR_IBL,
                                                        values=models.SPECULAR_IBL.values + (extra,)))
    keys = {a.key for a in catalogue._tier_rows()}
    n = catalogue.TIER_VALUES["ibl_samples"][0]
    assert f"sibl_brand_new_n{n}_s64" in keys and f"whole_irradiance_map_brand_new_n{n}" in keys


def test_timing_cases_share_what_is_the_same_program_and_values():
    cases, aliases = catalogue.timing_cases({"ibl_bp_lambert", "dibl_sh_b3_w0", "sibl_split_sum_classic_s16",
                                             "sibl_importance_n8_s16", "sibl_importance_n8_s512",
                                             "sibl_importance_n32_s16"})
    # the paper's tiers at default values are the bp-lambert IBL baseline; shininess does not split a timing case,
    # the sample count does
    assert aliases["ibl_bp_lambert"] == aliases["dibl_sh_b3_w0"] == aliases["sibl_split_sum_classic_s16"] \
        == aliases["base_ibl"]
    assert aliases["sibl_importance_n8_s16"] == aliases["sibl_importance_n8_s512"] != aliases["sibl_importance_n32_s16"]

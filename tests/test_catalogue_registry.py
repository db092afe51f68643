"""The report's catalogue rows that enumerate models and choices come from the registry (lookdev/models.py):
every declared value has its row, and the rows' keys and configurations stay those the report has published."""

from lookdev.models import ABSORPTION, BOTTOM_FRESNEL, DIFFUSE, NORMALIZATION, SH_BANDS, SH_DIFFUSE, SPECULAR
from lookdev.named_config import NamedConfig
from lookdev.report import catalogue

PUBLISHED = [  # docs/report.md's rows, in order
    "on_full", "lambert", "on_qualitative", "on_eq24", "on_eq25", "on_eq25_shininess", "fon", "eon",
    "layer_exact", "abs_linear", "abs_none", "fresnel_constant", "layer_approx", "norm_exact", "norm_linear",
    "sh2_lambert", "sh3_lambert", "sh4_lambert", "sh5_lambert", "on_none_sh3", "on_eq28_sh3", "on_eq28_29_sh3",
    "on_eq28_29_half_sh3", "on_exact_sh3", "on_bent_sh3", "on_eq28_29_sh2", "on_eq28_29_sh4", "on_eq28_29_sh5",
    "on_exact_irradiance_map", "on_bent_irradiance_map", "libl_linear",
    "libl_linear_fexact", "libl_exponential", "libl_refracted_sh3", "libl_refracted", "ibl_bp_lambert", "ibl_blinn_phong_specular", "ibl_ggx_specular"]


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
    assert [a.key for a in catalogue.ALL] == PUBLISHED
    named = {a.key: a.timed for a in catalogue.ALL}
    assert named["fon"] == "bp-fon" and named["lambert"] == "bp-lambert"
    assert named["on_eq24"] == "bp-on-full:diffuse=on_eq24"
    assert catalogue.BY_KEY["abs_linear"].config == \
        "layered-bp-lambert:absorption=linear,bottom_fresnel=exact,layer_solo=bottom"

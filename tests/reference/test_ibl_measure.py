"""The sphere harness of lookdev/reference/ibl_measure.py: shading points from the G-buffer, tiers against the brute force."""

import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.environment.image import Environment
from lookdev.reference.ibl_measure import (
    Reference,
    Tier,
    measure,
    render,
    shading_points,
    sphere_renderer,
    sphere_scene,
)

SIZE = (48, 48)


def harness(gl_ctx, radiance):
    env = Environment.from_array(radiance.astype(np.float32), "test")
    r = sphere_renderer(env, gl_ctx, subdivisions=4)
    render(r, sphere_scene("bp-lambert", {}), SIZE)
    points = shading_points(r, sphere_scene("bp-lambert", {}), SIZE)
    return r, Reference(env.radiance, points), points


def test_shading_points_are_the_sphere(gl_ctx):
    _, _, points = harness(gl_ctx, np.ones((64, 128, 3)))
    assert 0.5 * SIZE[0] * SIZE[1] < len(points.normals) < 0.8 * SIZE[0] * SIZE[1]
    assert np.all(np.sum(points.normals * points.eyes, axis=1) > -0.05)   # the camera sees the front


def test_constant_environment_is_exact_for_every_tier(gl_ctx):
    """Under constant radiance SH irradiance and the split sum (AmbientBRDF x lobe average) are exact."""
    r, ref, _ = harness(gl_ctx, np.full((64, 128, 3), 0.7))
    assert measure(r, ref, Tier("sh3", "diffuse", "bp-lambert"), {}, SIZE)["all"] < 2e-3
    for tier in (Tier("split_sum_classic", "specular", "bp-lambert"),
                 Tier("split_sum", "specular", "bp-lambert:specular_ibl=split_sum")):
        errs = measure(r, ref, tier, {"shininess": 64.0}, SIZE)
        assert errs["head-on"] < 3e-3 and errs["middle"] < 3e-3 and errs["grazing"] < 3e-3 and errs["all"] < 3e-3


def test_any_declared_lobe_is_measured_against_its_own_brute_force(gl_ctx):
    """Kind "lobe": under constant radiance the split sum of a Beckmann configuration is exact against the brute
    force of the Beckmann lobe (brute_force.lobe, on every sixth sphere pixel: its float64 twin is the slow part),
    and a Beckmann rendering read as GGX is not."""
    from lookdev.reference.ibl_measure import Points

    r, full, points = harness(gl_ctx, np.full((16, 32, 3), 0.7))
    keep = np.zeros(len(points.normals), bool)
    keep[::6] = True
    mask = points.mask.copy()
    mask[points.mask] = keep
    ref = Reference(full.radiance, Points(mask, points.normals[keep], points.eyes[keep]))
    errs = measure(r, ref, Tier("beckmann", "lobe", "bp-lambert:specular=beckmann"), {"roughness": 0.4}, SIZE)
    assert errs["all"] < 3e-3 and errs["grazing"] < 3e-3, errs
    wrong = measure(r, ref, Tier("beckmann", "ggx", "bp-lambert:specular=beckmann"), {"roughness": 0.4}, SIZE)
    assert wrong["all"] > 10 * errs["all"], (wrong, errs)


def test_a_wrong_tier_is_caught(gl_ctx):
    """A sky brighter above than below: 2 SH bands cannot hold the cosine lobe's band-2 response."""
    d = latlong.texel_directions(64, 128)
    rad = np.repeat(np.maximum(d[..., 1:2], 0.0) ** 4 * 5.0 + 0.1, 3, axis=-1)
    r, ref, _ = harness(gl_ctx, rad)
    good = measure(r, ref, Tier("sh5", "diffuse", "bp-lambert:sh_bands=5"), {}, SIZE)["all"]
    bad = measure(r, ref, Tier("sh2", "diffuse", "bp-lambert:sh_bands=2"), {}, SIZE)["all"]
    assert good < 0.02 and bad > 3 * good


def test_bench_ibl_refuses_an_unknown_tier():
    import subprocess
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_ibl.py"
    proc = subprocess.run([sys.executable, str(bench), "--tiers", "split_sum,importance 999"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "unknown tiers: importance 999" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("taps", ["0", "2,x", "17"])
def test_bench_lobe_taps_refuses_a_bad_tap_count(taps):
    import subprocess
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_lobe_taps.py"
    proc = subprocess.run([sys.executable, str(bench), "--taps", taps], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "--taps" in proc.stderr and "Traceback" not in proc.stderr

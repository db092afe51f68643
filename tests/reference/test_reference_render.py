"""`lookdev render --reference`: the Monte Carlo ground truth of a scene, its stop rules, metadata and bad input."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lookdev.io.images import read_pixels, write_exr_atomic

ROOT = Path(__file__).resolve().parents[2]
SMALL = "96x54"


def lookdev(*args):
    return subprocess.run([sys.executable, "-m", "lookdev", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)


def attributes(spec) -> dict:
    return {a.name: a.value for a in spec.extra_attribs}


@pytest.fixture(scope="module")
def constant_env(tmp_path_factory):
    path = tmp_path_factory.mktemp("env") / "constant.exr"
    write_exr_atomic(path, np.full((64, 128, 3), 0.75, np.float32))
    return path


def test_lambert_under_a_constant_environment_equals_the_real_time_render(tmp_path, constant_env):
    """Under constant radiance L the Lambert diffuse is albedo L, which SH represent exactly and the integrator's
    control variate integrates with zero variance: the reference and the real-time image agree to float
    precision, and a wrong radiance scale or rotation of the points would show."""
    common = ["--env", str(constant_env), "--config", "bp-lambert:debug_view=diffuse", "--size", SMALL,
              "--set", "env_intensity=1.7", "--set", "env_rotation=40"]
    assert lookdev("render", *common, "--out", str(tmp_path / "rt.exr")).returncode == 0
    result = lookdev("render", *common, "--reference", "--spp", "128", "--out", str(tmp_path / "ref.exr"))
    assert result.returncode == 0, result.stderr
    assert "128 samples per pixel" in result.stdout
    rt, _ = read_pixels(tmp_path / "rt.exr")
    ref, spec = read_pixels(tmp_path / "ref.exr")
    assert np.isfinite(ref).all()
    assert np.abs(rt - ref).max() <= 2e-3 * rt.max()
    meta = attributes(spec)
    assert meta["lookdev:reference"] == "monte carlo"
    assert meta["lookdev:reference_spp"] == "128"
    assert float(meta["lookdev:reference_noise"]) < 1e-4        # zero-variance control variate
    assert meta["lookdev:reference_converged"] == "true"


def test_noise_target_is_reached_and_recorded(tmp_path):
    """Studio environment, the default material: accumulation stops at the noise target (not before)."""
    out = tmp_path / "ref.png"
    result = lookdev("render", "--reference", "--noise", "0.03", "--size", SMALL, "--out", str(out))
    assert result.returncode == 0, result.stderr
    img, spec = read_pixels(out)
    assert img.any()
    meta = attributes(spec)
    assert float(meta["lookdev:reference_noise"]) <= 0.03
    assert int(meta["lookdev:reference_spp"]) >= 256                  # at least the four first batches
    assert meta["lookdev:reference_converged"] == "true"
    assert "batch-means standard error" in meta["lookdev:reference_estimator"]


def test_reference_is_close_to_the_real_time_image_on_a_real_environment(tmp_path):
    """The ground truth differs from the real-time approximations by the error the report measures (percent,
    not a factor): a wrong exposure, intensity or pixel placement would be far off."""
    common = ["--size", SMALL, "--set", "exposure=0.5"]
    assert lookdev("render", *common, "--out", str(tmp_path / "rt.exr")).returncode == 0
    assert lookdev("render", *common, "--reference", "--spp", "256", "--out", str(tmp_path / "ref.exr")).returncode == 0
    rt, _ = read_pixels(tmp_path / "rt.exr")
    ref, _ = read_pixels(tmp_path / "ref.exr")
    surface = np.abs(rt - ref).max(axis=-1) > 0
    assert surface.sum() > 500
    rel = np.sqrt(np.mean((rt - ref)[surface] ** 2)) / np.sqrt(np.mean(ref[surface] ** 2))
    assert 0.005 < rel < 0.25


@pytest.mark.parametrize("args, message", [
    (["--reference", "--spp", "5"], "--spp 5 is out of range"),
    (["--reference", "--spp", "9999999"], "out of range"),
    (["--reference", "--noise", "0"], "--noise 0.0 is out of range"),
    (["--reference", "--noise", "nan"], "out of range"),
    (["--reference", "--spp", "256", "--noise", "0.01"], "give one of them"),
    (["--spp", "256"], "add --reference"),
    (["--reference", "--env", "none", "--light", "1,1,1"], "this scene has none"),
    (["--reference", "--light", "1,1,1"], "remove the directional lights"),
    (["--reference", "--config", "bp-lambert:debug_view=normal"], "debug view 'normal'"),
    (["--reference", "--timings"], "does not apply to --reference"),
])
def test_bad_reference_input(tmp_path, args, message):
    out = tmp_path / "a.png"
    result = lookdev("render", "--size", SMALL, *args, "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert message in result.stderr, result.stderr
    assert not out.exists()


def test_a_mesh_with_its_own_part_materials_is_refused_unless_they_are_off(tmp_path):
    """The integrator shades one uniform material: a glTF whose parts carry materials needs --no-mesh-materials."""
    import trimesh

    boxes = []
    for i, colour in enumerate(([1.0, 0.0, 0.0, 1.0], [0.0, 0.2, 1.0, 1.0])):
        box = trimesh.creation.box()
        box.apply_translation([1.6 * i, 0.0, 0.0])
        box.visual = trimesh.visual.TextureVisuals(
            uv=np.zeros((len(box.vertices), 2)),
            material=trimesh.visual.material.PBRMaterial(baseColorFactor=colour, metallicFactor=0.0))
        boxes.append(box)
    mesh = tmp_path / "two.glb"
    trimesh.Scene(boxes).export(mesh)
    out = tmp_path / "a.exr"
    result = lookdev("render", "--reference", "--spp", "128", "--mesh", str(mesh), "--size", SMALL, "--out", str(out))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "add --no-mesh-materials" in result.stderr, result.stderr
    assert not out.exists()
    result = lookdev("render", "--reference", "--spp", "128", "--mesh", str(mesh), "--no-mesh-materials",
                     "--size", SMALL, "--out", str(out))
    assert result.returncode == 0, result.stderr
    img, _ = read_pixels(out)
    assert np.isfinite(img).all() and img.any()

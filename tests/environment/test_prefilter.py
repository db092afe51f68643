"""The prefiltered environment chain: its numpy twin against the closed form, and the GPU against both."""

import numpy as np
import pytest

from lookdev import HDRI_DIR
from lookdev.environment import latlong
from lookdev.environment.prefilter import chain_layout, reference_lobe_average
from lookdev.render.env_maps import PrefilteredEnvironment


def linear_env(h, w):
    d = latlong.texel_directions(h, w)
    return (1.0 + d).astype(np.float32)


def lobe_average_of_linear(d, p):
    """The normalised (R.w)^p average of w over the hemisphere about R is R (p+1)/(p+2)."""
    return 1.0 + d * (p + 1.0) / (p + 2.0)


def test_layout():
    layout = chain_layout(1024, 512)
    assert layout.levels == 8 and layout.power(1) == pytest.approx(layout.p0 / 4)
    assert 1.0 / np.sqrt(layout.p0) == pytest.approx(2 * 2 * np.pi / 1024)


@pytest.mark.parametrize("p", [0.4, 6.5, 104.0])
def test_reference_matches_closed_form(p):
    rad = linear_env(64, 128)
    d = latlong.dir_from_uv(np.array([0.1, 0.5, 0.8]), np.array([0.2, 0.5, 0.9]))
    np.testing.assert_allclose(reference_lobe_average(rad, d, p), lobe_average_of_linear(d, p), atol=2e-3)


@pytest.fixture(scope="module")
def programs(gl_ctx):
    from lookdev.render.shaderlib import ProgramCache

    return ProgramCache(gl_ctx)


def chain_level(pre, level, h0, w0):
    w, h = w0 >> level, h0 >> level
    rgba = np.frombuffer(pre.chain.read(level=level), np.float16).reshape(h, w, 4).astype(np.float64)
    return rgba[..., :3], latlong.texel_directions(h, w)


@pytest.mark.gpu
def test_gpu_chain_of_a_linear_environment(gl_ctx, programs):
    rad = linear_env(128, 256)
    pre = PrefilteredEnvironment(gl_ctx, programs, rad)
    level0, _ = chain_level(pre, 0, 128, 256)
    np.testing.assert_allclose(level0, rad, rtol=2 ** -11)   # half-float storage
    for level in range(1, pre.layout.levels):
        gpu, d = chain_level(pre, level, 128, 256)
        # measured worst case 0.054 (near the poles, where the box-filtered latlong mips are coarsest)
        np.testing.assert_allclose(gpu, lobe_average_of_linear(d, pre.layout.power(level)), atol=0.065)
    pre.release()


@pytest.mark.gpu
def test_gpu_chain_of_a_real_environment(gl_ctx, programs):
    from lookdev.environment.image import load_environment

    env = load_environment(HDRI_DIR / "courtyard.exr")
    rad = env.radiance.reshape(128, 4, 256, 4, 3).mean(axis=(1, 3))
    pre = PrefilteredEnvironment(gl_ctx, programs, rad)
    for level in range(1, pre.layout.levels):
        gpu, d = chain_level(pre, level, 128, 256)
        ref = reference_lobe_average(rad, d.reshape(-1, 3), pre.layout.power(level)).reshape(gpu.shape)
        error = np.sqrt(((gpu - ref) ** 2).mean() / (ref ** 2).mean())
        assert error < 0.1, (level, error)   # measured 0.079, 0.067, 0.043, 0.028, 0.021
    pre.release()

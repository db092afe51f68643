"""Importance sampling of an environment by luminance (lookdev/environment/sampling.py): each sample lies in the
texel whose radiance it carries, its density is that texel's luminance over the environment's, the estimator of an
integral with it converges to the brute force, a prefix is the shorter table, and a black environment has
nothing to sample."""

import numpy as np

from lookdev.environment import generate as envgen, latlong
from lookdev.environment.image import LUMINANCE
from lookdev.environment.sampling import env_samples, pdf_scale, radical_inverse
from lookdev.shading.specular_ibl import nearest_texel


def test_radical_inverse():
    np.testing.assert_allclose(radical_inverse(np.arange(5), 2), [0, 0.5, 0.25, 0.75, 0.125])
    np.testing.assert_allclose(radical_inverse(np.arange(4), 3), [0, 1 / 3, 2 / 3, 1 / 9])


def test_samples_carry_their_texels_and_density():
    rad = envgen.generate("lamps", 3, (64, 32)).astype(np.float64)
    s = env_samples(rad, 512)
    assert s.count == 512
    np.testing.assert_allclose(np.linalg.norm(s.directions, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_array_equal(nearest_texel(rad, s.directions), s.radiance)
    np.testing.assert_allclose(s.pdf, (s.radiance @ LUMINANCE) * pdf_scale(rad), rtol=1e-12)
    h, w, _ = rad.shape
    total = np.sum((rad @ LUMINANCE) * latlong.texel_solid_angles(h, w)[:, None])
    assert abs(s.scale * total - 1.0) < 1e-12
    # most samples land on the lamps, which hold most of the energy in a few texels
    assert np.mean(s.radiance @ LUMINANCE > 10.0) > 0.5


def test_the_estimate_converges_to_the_brute_force():
    """Irradiance by environment samples alone, sum L max(0, N.w) / (n p), against the texel sum (the cosine is
    smooth over a texel, so its centre stands for it)."""
    rad = envgen.generate("sun", 5, (128, 64)).astype(np.float64)
    N = latlong.dir_from_uv(np.array([0.1, 0.4, 0.7]), np.array([0.3, 0.5, 0.2]))
    h, w, _ = rad.shape
    flux = (rad * latlong.texel_solid_angles(h, w)[:, None, None]).reshape(-1, 3)
    want = np.maximum(N @ latlong.texel_directions(h, w).reshape(-1, 3).T, 0.0) @ flux   # the texel sum
    errs = []
    for n in (64, 8192):
        s = env_samples(rad, n)
        got = (np.maximum(N @ s.directions.T, 0.0) / (n * s.pdf)[None, :]) @ s.radiance
        errs.append(np.sqrt(np.sum((got - want) ** 2) / np.sum(want ** 2)))
    assert errs[1] < 0.01 and errs[1] < errs[0], errs


def test_a_prefix_is_the_shorter_table_and_black_has_none():
    rad = envgen.generate("window", 1, (32, 16)).astype(np.float64)
    long, short = env_samples(rad, 100), env_samples(rad, 37)
    np.testing.assert_array_equal(long.first(37).directions, short.directions)
    black = env_samples(np.zeros((8, 16, 3)), 16)
    assert black.count == 0 and black.scale == 0.0
    table = black.table()
    assert table.shape == (2, 1, 4) and not table.any()

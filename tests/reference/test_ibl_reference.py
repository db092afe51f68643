"""The brute-force IBL reference (lookdev/reference/brute_force.py) against closed forms and the Eq 1 numpy twin."""

import numpy as np
import pytest

from lookdev.reference import brute_force as ibl_reference
from lookdev.environment import latlong
from lookdev.registry.config import ShaderConfig
from lookdev.shading.ambient_brdf import ambient_brdf_integral
from lookdev.shading.specular import specular_radiance


def unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_downsample_keeps_flux():
    rng = np.random.default_rng(1)
    rad = rng.random((32, 64, 3))
    omega = latlong.texel_solid_angles(32, 64)[:, None, None]
    small = latlong.downsample(rad, 4)
    assert small.shape == (8, 16, 3)
    np.testing.assert_allclose((small * latlong.texel_solid_angles(8, 16)[:, None, None]).sum((0, 1)),
                               (rad * omega).sum((0, 1)), rtol=1e-12)
    with pytest.raises(ValueError):
        latlong.downsample(rad, 3)


def test_irradiance_of_constant_and_linear_environments():
    n = unit([[0, 1, 0], [1, 0, 0], [0.3, -0.5, 0.8], [0, -1, 0]])
    const = np.full((128, 256, 3), 2.0)
    np.testing.assert_allclose(ibl_reference.irradiance(const, n), 2.0 * np.pi, rtol=2e-3)
    # L(w) = 1 + w.x: E(N) = pi + (2 pi / 3) N.x (the clamped cosine's band-1 constant)
    d = latlong.texel_directions(128, 256)
    linear = np.repeat(1.0 + d[..., :1], 3, axis=-1)
    np.testing.assert_allclose(ibl_reference.irradiance(linear, n)[:, 0], np.pi + 2 * np.pi / 3 * n[:, 0],
                               rtol=3e-3)


@pytest.mark.parametrize("s", [4.0, 64.0])
def test_specular_under_constant_radiance_is_the_ambient_brdf(s):
    """Under L = 1, F0 A + B is the AmbientBRDF integral (Gotanda 2010) computed independently by quadrature."""
    rad = np.ones((256, 512, 3))
    mus = np.array([0.2, 0.6, 0.95])
    n = np.tile([0.0, 1.0, 0.0], (len(mus), 1))
    e = np.stack([np.sqrt(1 - mus ** 2), mus, np.zeros_like(mus)], axis=1)
    a, b = ibl_reference.blinn_phong(rad, n, e, s)
    expected = np.array([ambient_brdf_integral(mu, s) for mu in mus])   # (A, B) per mu
    np.testing.assert_allclose(a[:, 0], expected[:, 0], rtol=1e-2)
    np.testing.assert_allclose(b[:, 0], expected[:, 1], rtol=3e-2, atol=2e-4)


def test_specular_of_one_bright_texel_is_eq1(monkeypatch):
    """One lit texel summed as one point (no sub-cells, tested below): the sum is that texel's flux times the Eq 1
    specular of lookdev/shading/specular.py."""
    monkeypatch.setattr(ibl_reference, "MAX_SUBCELLS", 1)
    h, w = 128, 256
    rad = np.zeros((h, w, 3))
    j, i = 40, 100
    rad[j, i] = (5.0, 3.0, 1.0)
    light = latlong.texel_directions(h, w)[j, i]
    omega = latlong.texel_solid_angles(h, w)[j]
    n = unit([[0.1, 1.0, 0.2], [0.0, 1.0, 0.0], [0.5, 0.5, 0.0]])
    e = unit(2 * (n @ light)[:, None] * n - light + np.array([0.02, 0.0, 0.01]))  # near the mirror direction
    s = 200.0
    f0 = np.array([0.04, 0.5, 1.0])
    a, b = ibl_reference.blinn_phong(rad, n, e, s)
    want = specular_radiance(ShaderConfig(), n, np.tile(light, (3, 1)), e, f0, s) * rad[j, i] * omega
    # at s = 200 a 256-wide environment is summed at full resolution (no downsampling blurs the texel)
    factor = ibl_reference.specular_downsample_factor(w, s)
    assert factor == 1
    np.testing.assert_allclose(f0 * a + b, want, rtol=5e-4, atol=1e-12)   # N.L = 0.015 at the third


def test_culling_changes_nothing(monkeypatch):
    rng = np.random.default_rng(3)
    rad = rng.random((64, 128, 3)) ** 8 * 50.0      # a few bright texels over a dark sky
    n = unit(rng.normal(size=(200, 3)))
    e = unit(n + rng.normal(size=(200, 3)) * 0.7)
    culled = ibl_reference.blinn_phong(rad, n, e, 300.0)
    monkeypatch.setattr(ibl_reference, "CULL_RATIO", 1e-300)     # the cone covers the whole sphere
    full = ibl_reference.blinn_phong(rad, n, e, 300.0)
    # to float32 rounding: without culling the groups of points are not halved (brute_force._groups), so each
    # point's sum runs over other texels in another order
    for c, f in zip(culled, full):
        np.testing.assert_allclose(c, f, rtol=1e-4, atol=1e-7 * np.abs(f).max())


def test_ggx_is_the_lobe_summed_over_every_texel(monkeypatch):
    """One lit texel summed as one point (no sub-cells): the GGX sum is its flux times ggx_radiance (lookdev/shading/ggx.py, written separately);
    under constant radiance it is the GGX table (Karis 2013's pre-integration)."""
    from lookdev.shading.ggx import ggx_ambient, ggx_radiance

    monkeypatch.setattr(ibl_reference, "MAX_SUBCELLS", 1)
    h, w = 128, 256
    rad = np.zeros((h, w, 3))
    j, i = 40, 100
    rad[j, i] = (5.0, 3.0, 1.0)
    light = latlong.texel_directions(h, w)[j, i]
    omega = latlong.texel_solid_angles(h, w)[j]
    n = unit([[0.1, 1.0, 0.2], [0.0, 1.0, 0.0], [0.5, 0.5, 0.0]])
    e = unit(2 * (n @ light)[:, None] * n - light + np.array([0.05, 0.0, 0.02]))
    f0 = np.array([0.04, 0.5, 1.0])
    a, b = ibl_reference.ggx(rad, n, e, 0.3)
    want = ggx_radiance(n, np.tile(light, (3, 1)), e, f0, 0.3) * rad[j, i] * omega
    np.testing.assert_allclose(f0 * a + b, want, rtol=2e-3, atol=1e-12)
    mus = np.array([0.3, 0.7, 0.95])
    n = np.tile([0.0, 1.0, 0.0], (3, 1))
    e = np.stack([np.sqrt(1 - mus ** 2), mus, np.zeros(3)], axis=1)
    a, b = ibl_reference.ggx(np.ones((128, 256, 3)), n, e, 0.5)
    np.testing.assert_allclose(a[:, 0] + b[:, 0], ggx_ambient(mus, np.full(3, 0.5), np.ones(3))[:, 0], rtol=1e-2)


def test_sub_cells_agree_with_a_quadrature_twice_as_fine(monkeypatch):
    """Where the lobe is narrower than TEXELS_PER_LOBE texels (s = 512 on a 64-wide environment, grazing and
    head-on), texels near the peak are summed as sub-cells: the sum agrees with one on cells twice as fine to
    1%, where one point per texel is several times further off."""
    from lookdev.environment import generate as envgen

    rad = envgen.generate("sun", 7, (64, 32))
    rng = np.random.default_rng(5)
    n = unit(rng.normal(size=(200, 3)))
    e = unit(n + rng.normal(size=(200, 3)) * 0.9)
    keep = np.sum(n * e, axis=1) > 0.1
    n, e = n[keep][:60], e[keep][:60]
    assert ibl_reference.specular_subcells(64, 512.0, 0.2) > 1
    got = ibl_reference.blinn_phong(rad, n, e, 512.0)
    with monkeypatch.context() as m:
        m.setattr(ibl_reference, "TEXELS_PER_LOBE", 2 * ibl_reference.TEXELS_PER_LOBE)
        m.setattr(ibl_reference, "MAX_SUBCELLS", 2 * ibl_reference.MAX_SUBCELLS)
        fine = ibl_reference.blinn_phong(rad, n, e, 512.0)
    with monkeypatch.context() as m:
        m.setattr(ibl_reference, "MAX_SUBCELLS", 1)
        points = ibl_reference.blinn_phong(rad, n, e, 512.0)

    def rel(x, y):
        return float(np.sqrt(np.sum((x[0] + x[1] - y[0] - y[1]) ** 2) / np.sum((y[0] + y[1]) ** 2)))

    assert rel(got, fine) < 0.01, rel(got, fine)
    assert rel(points, fine) > 3 * rel(got, fine), (rel(points, fine), rel(got, fine))


def test_ggx_sub_cells_agree_with_a_quadrature_twice_as_fine(monkeypatch):
    """The same for GGX at roughness 0.2 (alpha 0.04) on a 64-wide environment."""
    from lookdev.environment import generate as envgen

    rad = envgen.generate("lamps", 2, (64, 32))
    rng = np.random.default_rng(6)
    n = unit(rng.normal(size=(120, 3)))
    e = unit(n + rng.normal(size=(120, 3)) * 0.9)
    keep = np.sum(n * e, axis=1) > 0.1
    n, e = n[keep][:40], e[keep][:40]
    got = ibl_reference.ggx(rad, n, e, 0.2)
    with monkeypatch.context() as m:
        m.setattr(ibl_reference, "TEXELS_PER_LOBE", 2 * ibl_reference.TEXELS_PER_LOBE)
        m.setattr(ibl_reference, "MAX_SUBCELLS", 2 * ibl_reference.MAX_SUBCELLS)
        fine = ibl_reference.ggx(rad, n, e, 0.2)
    err = float(np.sqrt(np.sum((got[0] + got[1] - fine[0] - fine[1]) ** 2) / np.sum((fine[0] + fine[1]) ** 2)))
    assert err < 0.01, err

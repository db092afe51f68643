"""sh_diffuse = bent (lookdev/shading/bent_ibl.py): the bend tables against independent integrals of the models, and
the bent irradiance (with its band-2 correction) against the numeric integral of the models' BRDF under an
environment. The GPU side is checked
against these twins by tests/shading/test_gpu_diffuse.py (diffuse_ibl of every sh_diffuse value) and tests/registry/test_registry.py
(every model's bend and band2 operations), and the rendered irradiance-map path against the brute force here."""

import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.registry.config import ShaderConfig, parse_config
from lookdev.errors import LookdevError
from lookdev.shading import bent_ibl, diffuse_ibl

MUS = np.linspace(0.0, 1.0, bent_ibl.BEND_COLS)
ROW_SIGMAS = [u / (1.0 - u) for u in np.linspace(0.0, bent_ibl.U_MAX, bent_ibl.BEND_ROWS)]


@pytest.mark.parametrize("model, tol", [("on_eq25", 1e-4), ("on_qualitative", 1e-4), ("fon", 1e-4), ("eon", 1e-4),
                                        ("on_full", 5e-3)])
def test_table_albedo_is_the_models_closed_form(model, tol):
    """The quadrature's DC term against each model's Eq 26 closed form (the full model's K fit and clamp: <= 4.5e-3)."""
    albedo = bent_ibl.bend_albedo(model)
    cfg = ShaderConfig(diffuse=model, sh_diffuse="exact")
    for i, sigma in enumerate(ROW_SIGMAS):
        closed = diffuse_ibl.directional_albedo(cfg, MUS, np.full(3, bent_ibl.BEND_RHO), sigma, 1.0)[:, 0]
        np.testing.assert_allclose(albedo[i], closed, atol=tol)


def _eq25_independent(mu, sigma, n=400):
    """beta of Eq 25 by a midpoint rule over the hemisphere, Eq 25 written out from its printed constants."""
    s2 = sigma * sigma
    c1, c2 = 1.0 - 0.5 * s2 / (s2 + 0.65), 0.45 * s2 / (s2 + 0.09)
    th = (np.arange(n) + 0.5) / n * (np.pi / 2)
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * (2 * np.pi)
    T, P = np.meshgrid(th, ph, indexing="ij")
    L = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    e = np.array([np.sqrt(1 - mu * mu), 0.0, mu])
    nl = L[..., 2]
    sq = L @ e - mu * nl
    t = np.where(sq >= 0.0, nl / np.maximum(nl, mu), nl)
    f = np.maximum(c1 * nl + c2 * sq * t, 0.0) * np.sin(T)
    return np.arctan2(np.sum(f * L[..., 0]), np.sum(f * L[..., 2]))


@pytest.mark.parametrize("mu, sigma", [(0.05, 0.5), (0.3, 0.25), (0.6, 1.0), (0.9, 0.5), (0.2, 3.0)])
def test_eq25_bend_matches_an_independent_integral(mu, sigma):
    got = bent_ibl.on_eq25_bend(np.array([mu]), sigma)[0]
    assert got == pytest.approx(_eq25_independent(mu, sigma), abs=np.radians(0.4))
    assert got > np.radians(0.5)         # the lobe leans towards E


def test_bend_vanishes_for_lambert_and_head_on():
    for model in bent_ibl.BENT_MODELS:
        table = bent_ibl.bend_table(model)
        assert np.all(np.abs(table[0, :, 0]) < 1e-6)        # sigma = 0 is Lambert: the moment is along N
        assert np.all(table[:, -1, 0] == 0.0)                # N.E = 1: along N by symmetry
    assert np.all(bent_ibl.no_bend(MUS) == 0.0)


def test_bent_normal_leans_towards_the_eye_and_is_unit():
    N = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    E = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])        # grazing, and along N (no tangent)
    D = bent_ibl.bent_normal(N, E, np.array([0.3, 0.3]))
    np.testing.assert_allclose(D[0], [np.sin(0.3), 0.0, np.cos(0.3)], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(D, axis=1), 1.0)
    assert np.all(np.isfinite(D))
    np.testing.assert_array_equal(bent_ibl.bent_normal(N, E, np.zeros(2)), N)


def _sky(h=32, w=64):
    d = latlong.texel_directions(h, w)
    sun = 60.0 * (np.sum((d - latlong.dir_from_uv(0.3, 0.35)) ** 2, axis=-1) < 0.05)[..., None]
    return 0.2 + 1.5 * np.maximum(d[..., 1:2], 0.0) + sun * np.array([1.0, 0.8, 0.6])


def _court(h=32, w=64):
    """A strong band 2 (as courtyard, whose band 2 is as strong as its DC: a bright band of sky over a dark court),
    band-limited: 0.3 + 0.4 u + 1.2 u^2 along a tilted axis u, positive everywhere."""
    u = latlong.texel_directions(h, w) @ (np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2]))
    return (0.3 + 0.4 * u + 1.2 * u * u)[..., None] * np.array([1.0, 0.9, 0.8])


def _directions(n=300, seed=3):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + rng.normal(size=(n, 3)) * 1.2
    E -= np.minimum(np.sum(E * N, 1), 0.0)[:, None] * N * 1.05     # front-facing eyes, grazing ones included
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    return N, E


def _bent_against_the_integral(rad, sigma, model="on_eq25"):
    """The exact integral of the model's BRDF over every texel at (N, E) of `_directions` against the bent read
    on the exact irradiance (diffuse_ibl = irradiance_map's table) with the band-2 correction from the SH (3
    bands), without it (sh_bands = 2) and the flat exact-albedo read: their relative RMS errors."""
    from lookdev.environment import sh
    from lookdev.registry.config import twin_call

    h, w, _ = rad.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    flux = rad.reshape(-1, 3) * np.repeat(latlong.texel_solid_angles(h, w), w)[:, None]
    coeffs = sh.project(rad, 3)
    N, E = _directions()
    cfg = ShaderConfig(diffuse=model, sh_diffuse="bent")
    rho = np.full(3, bent_ibl.BEND_RHO)          # the albedo the rho-dependent models' tables are integrated at
    truth = np.zeros((len(N), 3))
    for i in range(len(N)):
        n = len(dirs)
        f = twin_call(cfg, "diffuse", "radiance", N=np.broadcast_to(N[i], (n, 3)), L=dirs,
                      E=np.broadcast_to(E[i], (n, 3)), rho=np.broadcast_to(rho, (n, 3)), sigma=np.full(n, sigma),
                      shininess=np.full(n, 1.0))
        truth[i] = np.sum(f * flux, axis=0)

    def exact_irradiance(normals):
        return (np.maximum(normals @ dirs.T, 0.0) @ flux)[None]

    def rms(a):
        return np.sqrt(np.mean((a - truth) ** 2) / np.mean(truth ** 2))

    def sh_bands(d):
        return sh.irradiance_bands(coeffs, d)

    corrected = diffuse_ibl.diffuse_ibl(cfg, N, E, rho, sigma, 1.0, exact_irradiance, sh_bands)
    bent = diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse=model, sh_diffuse="bent", sh_bands=2), N, E, rho, sigma, 1.0,
                                   exact_irradiance)
    flat = diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse=model, sh_diffuse="exact"), N, E, rho, sigma, 1.0,
                                   exact_irradiance)
    return rms(corrected), rms(bent), rms(flat)


def test_bent_irradiance_halves_the_error_against_the_numeric_integral():
    """Eq 25 (sigma = 0.5) under a sky with a sun: the exact integral of the BRDF over every texel against
    albedo x E(N) (sh_diffuse = exact on the exact irradiance) and albedo x E(D) (bent, band 2 corrected)."""
    corrected, bent, flat = _bent_against_the_integral(_sky(), 0.5)
    # measured 3.9% / 13.4% (4.6% for bent before its band-2 correction)
    assert corrected < 0.4 * flat and corrected < 0.06 and corrected < bent, (corrected, bent, flat)


@pytest.mark.parametrize("model, sigma", [("on_eq25", 0.58), ("on_full", 1.0), ("eon", 0.58)])
def test_band2_correction_under_a_strong_band_2(model, sigma):
    """Under an environment whose band 2 is as strong as its DC, the plain bent read is far off (the Oren-Nayar
    lobe is no rotated cosine); the band-2 correction takes off four fifths of that. Measured 1.47 -> 0.26%
    (on_eq25), 2.42 -> 0.43% (on_full), 1.76 -> 0.28% (eon); the flat exact-albedo read 6.7-9.5%."""
    corrected, bent, flat = _bent_against_the_integral(_court(), sigma, model)
    assert corrected < 0.25 * bent and corrected < 0.008, (corrected, bent, flat)


def test_band2_correction_needs_the_sh_bands_on_the_exact_table():
    N, E = _directions(4)
    with pytest.raises(LookdevError, match="pass the SH bands as sh_bands"):
        diffuse_ibl.diffuse_ibl(ShaderConfig(diffuse="on_eq25", sh_diffuse="bent"), N, E, np.ones(3), 0.5, 1.0,
                                lambda n: np.ones((1, len(n), 3)))


def test_band2_vanishes_head_on_and_for_lambert():
    for model in bent_ibl.BENT_MODELS:
        table = bent_ibl.bend_table(model)
        assert np.all(table[:, -1, 2:4] == 0.0)              # N.E = 1: zonal about N, no tangent term
        assert np.all(np.abs(table[0, :, 1:4]) < 1e-5)       # sigma = 0 is Lambert: a clamped cosine exactly
    assert np.all(bent_ibl.no_band2(MUS) == 0.0)


def test_bent_is_an_oren_nayar_choice_with_a_clear_error():
    assert parse_config("bp-oren-nayar:sh_diffuse=bent,diffuse_ibl=irradiance_map").sh_diffuse == "bent"
    with pytest.raises(LookdevError, match="'sh_diffuse' does not apply"):
        parse_config("bp-lambert:sh_diffuse=bent")
    with pytest.raises(LookdevError, match="sh_diffuse='bend' is not one of .*bent"):
        parse_config("bp-oren-nayar:sh_diffuse=bend")


@pytest.mark.gpu
def test_the_renderer_on_the_irradiance_map_against_the_brute_force(gl_ctx):
    """The rendered sphere (bp-oren-nayar at skin's sigma, sh_diffuse = bent on the exact irradiance table, the
    band-2 correction from the environment's SH) against the exact integral of the Eq 25 BRDF over every texel at
    the normals and eyes it shaded, under the strong band 2 of `_court`: the correction (absent with sh_bands = 2)
    takes off most of the error. Measured 0.13% against 0.92%."""
    from lookdev.environment.image import Environment
    from lookdev.reference.ibl_measure import render, shading_points, sphere_renderer, sphere_scene
    from lookdev.registry.config import twin_call

    rad = _court()
    r = sphere_renderer(Environment.from_array(rad.astype(np.float32), "court"), gl_ctx, subdivisions=4)
    size = (40, 40)
    sigma = 0.58                                   # bp-oren-nayar reads sigma from shininess (Eq 21)
    params = {"shininess": 2.0 / sigma ** 2, "base_color": [0.5, 0.5, 0.5], "specular_scale": 0.0}
    tier = "bp-oren-nayar:sh_diffuse=bent,diffuse_ibl=irradiance_map,debug_view=diffuse"
    render(r, sphere_scene(tier, params), size)
    points = shading_points(r, sphere_scene(tier, params), size)
    h, w, _ = rad.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    flux = rad.reshape(-1, 3) * np.repeat(latlong.texel_solid_angles(h, w), w)[:, None]
    N = points.normals / np.linalg.norm(points.normals, axis=1, keepdims=True)
    E = points.eyes / np.linalg.norm(points.eyes, axis=1, keepdims=True)
    truth = np.zeros((len(N), 3))
    cfg = ShaderConfig(diffuse="on_eq25", sh_diffuse="bent")
    n = len(dirs)
    for i in range(len(N)):
        f = twin_call(cfg, "diffuse", "radiance", N=np.broadcast_to(N[i], (n, 3)), L=dirs,
                      E=np.broadcast_to(E[i], (n, 3)), rho=np.full((n, 3), 0.5), sigma=np.full(n, sigma),
                      shininess=np.full(n, 1.0))
        truth[i] = np.sum(f * flux, axis=0)
    errors = {}
    for bands in (3, 2):
        got = render(r, sphere_scene(tier + f",sh_bands={bands}", params), size)[points.mask]
        errors[bands] = np.sqrt(np.mean((got - truth) ** 2) / np.mean(truth ** 2))
    assert errors[3] < 0.3 * errors[2] and errors[3] < 0.004, errors

"""Real spherical harmonics for irradiance environment maps (numpy only).

Conventions (docs/conventions.md "Spherical harmonics"): real orthonormal SH evaluated on the world direction
(x, y, z) with the standard formulas (Y1-1 = 0.488603 y, Y10 = 0.488603 z, Y11 = 0.488603 x, ...; positive signs,
i.e. no Condon-Shortley phase), so the SH polar axis is world z while y is up. Coefficients are radiance
coefficients L_lm = integral of L(w) Y_lm(w) dw, shape (bands^2, 3), index l*l + l + m. Bands 1..5 (l <= 4).

`project` integrates a latlong image taken as constant over each texel's cell, so each basis function is integrated
exactly over each cell (for l = 0: the exact texel solid angle). The latlong grid is polar about +Y, so the
basis is not separable on it directly; it is separable for the auxiliary basis B(d) = Y(P d) with
P d = (-d.z, d.x, d.y) = (sin t cos p, sin t sin p, cos t) in latlong angles (t, p). Each band of B spans the same
space as the band of Y, so the projection sums over p per row (cos(m p) and sin(m p) weights), then over rows
(cell integrals of the associated Legendre functions), then maps each band to the Y basis with a fixed
(2l+1)^2 matrix.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import latlong

MAX_BANDS = 5
# P: world direction -> the frame whose z axis is the latlong pole (+Y); see the module docstring.
_P = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _check_bands(bands: int) -> int:
    if not isinstance(bands, (int, np.integer)) or not 1 <= bands <= MAX_BANDS:
        raise ValueError(f"SH band count must be an integer in [1, {MAX_BANDS}], got {bands!r}")
    return int(bands)


def bands_of(coeffs) -> int:
    """The band count of a coefficient array (bands^2, ...)."""
    n = np.shape(coeffs)[0]
    bands = math.isqrt(n)
    if bands * bands != n:
        raise ValueError(f"SH coefficient count {n} is not a square")
    return _check_bands(bands)


def index(l: int, m: int) -> int:
    """Storage index of (l, m): l*l + l + m (docs/conventions.md)."""
    return l * l + l + m


@functools.lru_cache(maxsize=None)
def normalisation(l: int, m: int) -> float:
    """The factor multiplying P_l^|m|(cos t) and cos(m p) / sin(|m| p) in the real Y_lm, in full float64."""
    # Real SH normalisation (Sloan 2008, "Stupid Spherical Harmonics (SH) Tricks", Eq. 1-3):
    # K_lm = sqrt((2l+1)/(4 pi) (l-|m|)!/(l+|m|)!), times sqrt(2) for m != 0
    m = abs(m)
    k = math.sqrt((2 * l + 1) * math.factorial(l - m) / (4.0 * math.pi * math.factorial(l + m)))
    return k * math.sqrt(2.0) if m else k


@functools.lru_cache(maxsize=None)
def a_hat(l: int) -> float:
    """Clamped-cosine convolution constant Â_l: pi, 2pi/3, pi/4, 0, -pi/24 for l = 0..4."""
    # Ramamoorthi and Hanrahan 2001, "An Efficient Representation for Irradiance Environment Maps", §3:
    # Â_1 = 2pi/3, Â_l = 0 for odd l > 1, Â_l = 2pi (-1)^(l/2-1) / ((l+2)(l-1)) * l! / (2^l ((l/2)!)^2) for even l
    if l == 1:
        return 2.0 * math.pi / 3.0
    if l % 2:
        return 0.0
    h = l // 2
    return (2.0 * math.pi * (-1.0) ** (h - 1) / ((l + 2) * (l - 1))
            * math.factorial(l) / (2.0 ** l * math.factorial(h) ** 2))


def _legendre_over_sin(z: np.ndarray, bands: int) -> dict[tuple[int, int], np.ndarray]:
    """Q_l^m(z) = P_l^m(z) / sin^m(t), without the Condon-Shortley phase, for 0 <= m <= l < bands."""
    # Associated Legendre recurrences (Press et al., Numerical Recipes 3rd ed., §6.7, with the phase dropped):
    # Q_m^m = (2m-1)!!, Q_{m+1}^m = (2m+1) z Q_m^m, (l-m) Q_l^m = (2l-1) z Q_{l-1}^m - (l+m-1) Q_{l-2}^m
    q = {}
    for m in range(bands):
        q[m, m] = np.full_like(z, float(math.prod(range(1, 2 * m, 2))))
        if m + 1 < bands:
            q[m + 1, m] = (2 * m + 1) * z * q[m, m]
        for l in range(m + 2, bands):
            q[l, m] = ((2 * l - 1) * z * q[l - 1, m] - (l + m - 1) * q[l - 2, m]) / (l - m)
    return q


def basis(d, bands: int = 3) -> np.ndarray:
    """Real orthonormal SH Y_lm of unit directions (..., 3) -> (..., bands^2) float64 (normalised first)."""
    # Y_lm = K_lm sqrt(2) Q_l^m(z) Re((x + i y)^m) for m > 0, K_l0 Q_l^0(z) for m = 0, and with Im(...) for
    # m < 0 (Sloan 2008, Eq. 1-3): sin^m(t) cos(m p) = Re((x + i y)^m) keeps it polynomial in (x, y, z).
    bands = _check_bands(bands)
    d = np.asarray(d, dtype=np.float64)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    q = _legendre_over_sin(z, bands)
    out = np.empty(d.shape[:-1] + (bands * bands,))
    c, s = np.ones_like(x), np.zeros_like(x)
    for m in range(bands):
        if m:
            c, s = x * c - y * s, x * s + y * c
        for l in range(m, bands):
            k = normalisation(l, m)
            out[..., index(l, m)] = k * q[l, m] * c
            if m:
                out[..., index(l, -m)] = k * q[l, m] * s
    return out


@functools.lru_cache(maxsize=1)
def _fit_directions() -> np.ndarray:
    """64 Fibonacci-sphere directions: a well-conditioned fixed set for solving per-band matrices (l <= 4)."""
    k = np.arange(64) + 0.5
    y = 1.0 - 2.0 * k / 64
    r = np.sqrt(1.0 - y * y)
    a = np.pi * (3.0 - math.sqrt(5.0)) * k
    return np.stack([r * np.cos(a), y, r * np.sin(a)], axis=-1)


def band_matrices(rotation: np.ndarray, bands: int) -> list[np.ndarray]:
    """Per-band matrices D_l with Y_l(Q d) = D_l Y_l(d) for an orthogonal 3x3 Q, l < bands."""
    # Band l of real SH is invariant under O(3) (Sloan 2008, §"Rotation"); D_l is found by least squares on
    # fixed directions, exact to rounding because both sides lie in the same (2l+1)-dimensional space.
    bands = _check_bands(bands)
    dirs = _fit_directions()
    a = basis(dirs, bands)
    b = basis(dirs @ np.asarray(rotation, dtype=np.float64).T, bands)
    out = []
    for l in range(bands):
        sl = slice(l * l, (l + 1) * (l + 1))
        out.append(np.linalg.lstsq(a[:, sl], b[:, sl], rcond=None)[0].T)
    return out


def _apply_bands(mats: list[np.ndarray], coeffs: np.ndarray) -> np.ndarray:
    out = np.empty_like(coeffs)
    for l, mat in enumerate(mats):
        sl = slice(l * l, (l + 1) * (l + 1))
        out[sl] = mat @ coeffs[sl]
    return out


@functools.lru_cache(maxsize=16)
def _projection_tables(h: int, w: int, bands: int) -> tuple[np.ndarray, np.ndarray]:
    """(phi table (w, 2*bands-1), row weights (bands^2, h*(2*bands-1))) for a latlong grid.

    The weights are the integrals of each basis function over each texel's cell (module docstring).
    """
    u, _ = latlong.texel_uv(h, w)
    phi = 2.0 * np.pi * (u - 0.5)
    dphi = 2.0 * np.pi / w
    ms = np.arange(-(bands - 1), bands)
    am = np.abs(ms)
    # column t = bands-1+m holds cos(m p) for m >= 0 and sin(|m| p) for m < 0, at the cell centres
    trig = np.where(ms >= 0, np.cos(am[None, :] * phi[:, None]), np.sin(am[None, :] * phi[:, None]))
    # integral of cos(m p) (or sin) over a cell = dphi * sinc(m dphi / 2) * its value at the centre
    half = am * dphi / 2.0
    phi_factor = dphi * np.where(am > 0, np.sin(half) / np.where(am > 0, half, 1.0), 1.0)
    # theta integral over each row of Q_l^m(cos t) sin^m(t) sin(t) dt: 16-point Gauss-Legendre per row (the
    # integrand is a trigonometric polynomial of degree <= 5, so this is exact to rounding for h >= 4)
    nodes, gw = np.polynomial.legendre.leggauss(16)
    top = np.pi * np.arange(h) / h
    theta = top[:, None] + (nodes[None, :] + 1.0) * (np.pi / (2.0 * h))
    gw = gw * (np.pi / (2.0 * h))
    z, sin_t = np.cos(theta), np.sin(theta)
    q = _legendre_over_sin(z, bands)
    # aux[k, j, t]: weight of row sum t of row j in the auxiliary coefficient k (basis B = Y o P)
    aux = np.zeros((bands * bands, h, 2 * bands - 1))
    for l in range(bands):
        for m in range(-l, l + 1):
            rows = (q[l, abs(m)] * sin_t ** (abs(m) + 1)) @ gw
            aux[index(l, m), :, bands - 1 + m] = normalisation(l, m) * phi_factor[bands - 1 + m] * rows
    # Y_l = M_l B_l with M_l the band matrix of P^T (since B(P^T d) = Y(d))
    weights = _apply_bands(band_matrices(_P.T, bands), aux.reshape(bands * bands, -1))
    trig.setflags(write=False)
    weights.setflags(write=False)
    return np.ascontiguousarray(trig), weights


def project_rows(rows: np.ndarray, y0: int, h: int, bands: int) -> np.ndarray:
    """The part of `project` contributed by the rows y0 .. y0 + len(rows) of an (h, w, 3) latlong image: the sum of
    project_rows over bands of rows is project() of the whole image (an image streamed band by band)."""
    bands = _check_bands(bands)
    r, w, _ = rows.shape
    trig, weights = _projection_tables(h, w, bands)
    t = 2 * bands - 1
    # (t, w) @ (w, 3) per row, on the rows as they lie (no transposed copy); in the rows' float type
    sums = np.matmul(trig.T.astype(rows.dtype), np.ascontiguousarray(rows)).astype(np.float64)   # (r, t, 3)
    band_weights = weights.reshape(bands * bands, h, t)[:, y0:y0 + r].reshape(bands * bands, r * t)
    return band_weights @ sums.reshape(r * t, 3)


def project(radiance: np.ndarray, bands: int = 3) -> np.ndarray:
    """Radiance coefficients L_lm (bands^2, 3) float64 of a latlong image (h, w, 3).

    Each texel is taken as constant over its cell: L_lm = sum_ij L_ij * integral over cell ij of Y_lm, the exact
    projection of the piecewise-constant image. For l = 0 the weight is Y00 times the exact texel solid angle,
    and a constant image has exactly zero l > 0 coefficients (point-sampling Y at texel centres instead leaves an
    O(1/h^2) error in band 2).
    """
    # L_lm = integral of L(w) Y_lm(w) dw (docs/conventions.md), separable form in the module docstring
    bands = _check_bands(bands)
    radiance = np.asarray(radiance)
    if radiance.ndim != 3 or radiance.shape[2] != 3:
        raise ValueError(f"a latlong radiance image must have shape (h, w, 3), got {radiance.shape}")
    h, w, _ = radiance.shape
    trig, weights = _projection_tables(h, w, bands)
    # rows (j, c) by columns i, in float64: one pass that also transposes
    rows = np.empty((h, 3, w))
    rows[...] = radiance.transpose(0, 2, 1)
    sums = (rows.reshape(h * 3, w) @ trig).reshape(h, 3, 2 * bands - 1)
    return weights @ sums.transpose(0, 2, 1).reshape(h * (2 * bands - 1), 3)


def eval_radiance(coeffs: np.ndarray, d) -> np.ndarray:
    """Reconstructed radiance sum L_lm Y_lm(d) for directions (..., 3) -> (..., 3)."""
    # truncated SH expansion L(d) = sum_lm L_lm Y_lm(d) (docs/conventions.md)
    coeffs = np.asarray(coeffs, dtype=np.float64)
    return basis(d, bands_of(coeffs)) @ coeffs


def a_hat_per_coeff(bands: int) -> np.ndarray:
    """Â_l repeated for each coefficient of band l, (bands^2,)."""
    return np.repeat([a_hat(l) for l in range(_check_bands(bands))], [2 * l + 1 for l in range(bands)])


def prescaled(coeffs: np.ndarray) -> np.ndarray:
    """The array the renderer uploads to u_sh: Â_l L_lm, float32 (bands^2, 3)."""
    # E(n) = sum Â_l L_lm Y_lm(n), Ramamoorthi and Hanrahan 2001 (equations.md §4);
    # the shader then evaluates sum u_sh[k] Y_k(n)
    coeffs = np.asarray(coeffs, dtype=np.float64)
    return np.ascontiguousarray((a_hat_per_coeff(bands_of(coeffs))[:, None] * coeffs).astype(np.float32))


def irradiance_bands(coeffs: np.ndarray, n) -> np.ndarray:
    """Per-band irradiance terms sum_m Â_l L_lm Y_lm(n): (bands, ..., 3) for normals (..., 3)."""
    # Ramamoorthi and Hanrahan 2001 (equations.md §4), split by band so that callers can scale bands
    # individually (the Oren-Nayar DC and linear-band scales, equations.md §4 Eq 28-29)
    coeffs = np.asarray(coeffs, dtype=np.float64)
    bands = bands_of(coeffs)
    y = basis(n, bands)
    scaled = a_hat_per_coeff(bands)[:, None] * coeffs
    out = np.empty((bands,) + y.shape[:-1] + (3,))
    for l in range(bands):
        sl = slice(l * l, (l + 1) * (l + 1))
        out[l] = y[..., sl] @ scaled[sl]
    return out


def irradiance(coeffs: np.ndarray, n) -> np.ndarray:
    """Irradiance E(n) = sum Â_l L_lm Y_lm(n) for unit normals (..., 3) -> (..., 3)."""
    # Ramamoorthi and Hanrahan 2001, "An Efficient Representation for Irradiance Environment Maps"
    # (equations.md §4)
    coeffs = np.asarray(coeffs, dtype=np.float64)
    return basis(n, bands_of(coeffs)) @ (a_hat_per_coeff(bands_of(coeffs))[:, None] * coeffs)


def rotate_y(coeffs: np.ndarray, degrees: float) -> np.ndarray:
    """Coefficients of the environment rotated by `degrees` about +Y: L'(d) = L(R_y(-r) d)."""
    # L'_lm = integral L(R^-1 d) Y_lm(d) dd = integral L(d) Y_lm(R d) dd = sum_m' D_l[m, m'] L_lm'
    # with Y_l(R d) = D_l Y_l(d), R = latlong.rotation_y(degrees) (docs/conventions.md "Environment rotation")
    coeffs = np.asarray(coeffs, dtype=np.float64)
    mats = band_matrices(latlong.rotation_y(degrees), bands_of(coeffs))
    return _apply_bands(mats, coeffs)


def min_irradiance(coeffs: np.ndarray, h: int = 64, w: int = 128) -> np.ndarray:
    """Per-channel minimum of the reconstructed irradiance over the texel directions of an h x w latlong grid, (3,).

    Negative values flag SH ringing (a bright sun), which the renderer clamps; for diagnostics only.
    """
    # E(n) of Ramamoorthi and Hanrahan 2001 (equations.md §4) at the texel-centre directions
    return irradiance(coeffs, latlong.texel_directions(h, w)).reshape(-1, 3).min(axis=0)

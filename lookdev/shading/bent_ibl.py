"""The view-bent irradiance of the Oren-Nayar models (`sh_diffuse = bent`): the numpy twin of
shaders/material/bent_ibl.glsl and the pre-integrated bend tables it reads.

Under an environment L(w) a diffuse model reflects L_o(E) = integral of L(w) f_r(w, E) (N.w)+ dw (equations.md
section 1, Eq 8 with the model's f_r). Written in the SH basis of the local frame (N = z, E in the xz plane), its
transfer T(w) = f_r (N.w)+ has a DC term (the Eq 26 albedo, a(mu) pi) and a linear term, the moment
m = integral of T(w) w dw, which for Lambert points along N and for every Oren-Nayar model leans towards E (the
back-scattering lobe). A clamped cosine around a unit direction D has DC pi and moment (2 pi / 3) D; so

    L_o  ~  a(mu) E(D) rho/pi,    D = cos(beta) N + sin(beta) t,   t = (E - (N.E) N)/|E - (N.E) N|,
    beta(mu, sigma) = atan2(m_x, m_z),

reproduces the model's SH bands 0 and (in direction) 1 with one irradiance lookup (SH or the exact irradiance
table of diffuse_ibl = irradiance_map) along the bent direction instead of N: Ramamoorthi and Hanrahan 2001's
irradiance, Sloan 2008's "bent normal" style lobe fit (Stupid SH Tricks, section on zonal-harmonic fitting) applied
to the Oren-Nayar transfer. For Eq 25 at sigma = 0.5, |m| (3/2pi) / a stays within 2.5% of 1 (a clamped cosine
has the right l = 1 length too), and beta reaches 14 degrees at grazing view.

Band 2. The clamped cosine matches the transfer's bands 0 and 1 but not its band 2: the Oren-Nayar lobe is not
a rotated cosine (it is flattened across the N-E plane and cut at N's horizon), and an environment whose band 2 is
as strong as its DC (courtyard: a bright sky band over a dark court) reads 6% dark (Eq 25 at sigma = 0.58: 7.5%
relative RMS over a view-facing hemisphere of normals, 4.1 points of it from band 2). The residual
R = T - (a/pi)(D.w)+ has zero DC, and its band-2 part is fixed by its second moments
M_ij = int R w_i w_j = S_ij - (a/4)(delta_ij + D_i D_j) (S the transfer's, the second term the clamped cosine's
about D); against the environment's band 2, L_2(w) = w^T Q w (Q traceless), int L R = sum M_ij Q_ij. In the frame
(t, b = N x t, N), with the SH irradiance band E_2(u) = A_2 u^T Q u (Ramamoorthi and Hanrahan 2001, A_2 = pi/4)
read at N, t and p, q = (t +- N)/sqrt 2:

    L_o  ~  (rho/pi) (a E(D) + k_N E_2(N) + k_t E_2(t) + k_c (E_2(p) - E_2(q))),
    k_N = 4 (M_NN - M_bb),  k_t = 4 (M_tt - M_bb),  k_c = 4 M_tN

(`band2_coefficients`), exact for the environment's band 2 on SH or on the exact irradiance table (which has all
bands of the clamped cosine; the correction reads the SH band 2 beside it), and absent below 3 SH bands.

Tables (one per Oren-Nayar model, stacked into the one texture `t_bend`, `table`): float32 (BEND_ROWS, BEND_COLS, 4)
of (beta, k_N, k_t, k_c); the numeric Eq 26 albedo per unit rho of the same quadrature is kept beside them
(`bend_albedo`, a check against each model's closed form). Column j:
mu = max(j/(BEND_COLS-1), EPS); row i: u = sigma/(1 + sigma) = (i/(BEND_ROWS-1)) U_MAX, U_MAX = the sigma range's
top mapped (sigma = 10). The row index is linear in u, which spends the rows where the models' coefficients move
(sigma^2/(sigma^2 + k) saturates by sigma ~ 2). Models whose f_r depends on rho (the full model's
inter-reflection, EON's multiple scattering) are integrated at rho = BEND_RHO.

Quadrature (deterministic): Gauss-Legendre in cos(theta_i) on [0, mu] and [mu, 1] (the kink of max(N.L, N.E)) and
in phi on [0, pi/2] and [pi/2, pi] (the sign switch of s_q at phi = pi/2; T is even in phi), BEND_QUAD nodes per
panel.
"""

from __future__ import annotations

import functools

import numpy as np

from ..registry import constants
from ..registry.choice import reads_config
from .ambient_brdf import table_lookup

BEND_ROWS, BEND_COLS = 17, 33
SIGMA_MAX = 10.0                            # top of the sigma parameter's declared range
U_MAX = SIGMA_MAX / (1.0 + SIGMA_MAX)
BEND_RHO = 0.5                              # albedo for the models whose f_r depends on rho
BEND_QUAD = 24
EPS = constants.EPS


def sigma_to_row(sigma):
    """Row coordinate in [0, 1] of a roughness: (sigma / (1 + sigma)) / U_MAX, sigma clamped at 0."""
    s = np.maximum(np.asarray(sigma, np.float64), 0.0)
    return s / (1.0 + s) / U_MAX


def transfer_moments(model: str, mu, sigma: float, rho: float = BEND_RHO, n: int = BEND_QUAD,
                     second: bool = False):
    """(a, m_x, m_z), each shaped like mu: the hemispherical integrals of T = f_r (N.L)+ (the model's numpy twin,
    lookdev.shading.diffuse through the registry) over L, a = (1/rho) int T dL (the Eq 26 albedo per unit rho) and
    m = (1/rho) int T L dL, in the local frame N = z, E = (sqrt(1 - mu^2), 0, mu); mu floored at EPS. second: also
    the second moments S_ij = (1/rho) int T L_i L_j dL, (a, m_x, m_z, S_xx, S_yy, S_zz, S_xz) (S_xy = S_yz = 0: T is
    even in y)."""
    from ..registry.config import ShaderConfig, twin_call

    mu = np.maximum(np.atleast_1d(np.asarray(mu, np.float64)), EPS)
    x, w = np.polynomial.legendre.leggauss(n)
    t, wt = 0.5 * (x + 1.0), 0.5 * w
    c = np.concatenate([t[None, :] * mu[:, None], mu[:, None] + t[None, :] * (1.0 - mu[:, None])], axis=1)
    wc = np.concatenate([wt[None, :] * mu[:, None], wt[None, :] * (1.0 - mu[:, None])], axis=1)    # (k, 2n)
    p = np.concatenate([0.5 * np.pi * t, 0.5 * np.pi * (1.0 + t)])
    wp = np.pi * np.concatenate([wt, wt])            # phi in [0, pi] twice (T is even in phi)
    C = np.repeat(c[:, :, None], len(p), axis=2)
    P = np.broadcast_to(p, C.shape)
    S = np.sqrt(np.maximum(1.0 - C * C, 0.0))
    L = np.stack([S * np.cos(P), S * np.sin(P), C], axis=-1).reshape(-1, 3)
    weight = (wc[:, :, None] * wp[None, None, :]).reshape(len(mu), -1)
    E = np.stack([np.sqrt(np.maximum(1.0 - mu * mu, 0.0)), np.zeros_like(mu), mu], axis=-1)
    E = np.repeat(E, C.shape[1] * C.shape[2], axis=0)
    count = len(L)
    T = twin_call(ShaderConfig(diffuse=model), "diffuse", "radiance", N=np.broadcast_to([0.0, 0.0, 1.0], (count, 3)),
                  L=L, E=E, rho=np.full((count, 3), rho), sigma=np.full(count, sigma),
                  shininess=np.full(count, 1.0))[:, 0].reshape(len(mu), -1) / rho
    L = L.reshape(len(mu), -1, 3)
    factors = [1.0, L[..., 0], L[..., 2]]
    if second:
        factors += [L[..., 0] ** 2, L[..., 1] ** 2, L[..., 2] ** 2, L[..., 0] * L[..., 2]]
    return tuple(np.sum(T * f * weight, axis=1) for f in factors)


def band2_coefficients(a, beta, sxx, syy, szz, sxz):
    """(k_N, k_t, k_c): the SH band-2 correction of the bent read (module docstring, "Band 2") from the transfer's
    albedo a, bend beta and second moments S (local frame, per unit rho). The residual R = T - (a/pi) (D.w)+ has
    M_ij = int R w_i w_j = S_ij - (a/4)(delta_ij + D_i D_j) (the clamped cosine's second moments), traceless since
    int R = 0, and int L R = sum_ij M_ij Q_ij for the environment's band 2 L_2(w) = w^T Q w; with
    Q_uu = E_2(u)/A_2 and Q_tN = (E_2(p) - E_2(q))/(2 A_2) (A_2 = pi/4, p, q = (t +- N)/sqrt 2) and
    Q_bb = -Q_tt - Q_NN, pi int L R = k_N E_2(N) + k_t E_2(t) + k_c (E_2(p) - E_2(q)) with k_N = 4 (M_zz - M_yy),
    k_t = 4 (M_xx - M_yy), k_c = 4 M_xz."""
    dx, dz = np.sin(beta), np.cos(beta)
    mxx = sxx - 0.25 * a * (1.0 + dx * dx)
    myy = syy - 0.25 * a
    mzz = szz - 0.25 * a * (1.0 + dz * dz)
    mxz = sxz - 0.25 * a * dx * dz
    return 4.0 * (mzz - myy), 4.0 * (mxx - myy), 4.0 * mxz


@functools.lru_cache(maxsize=None)
def _block(model: str) -> np.ndarray:
    """(BEND_ROWS, BEND_COLS, 5) float64 of (beta, k_N, k_t, k_c, a) of one model (module docstring)."""
    out = np.zeros((BEND_ROWS, BEND_COLS, 5))
    mus = np.linspace(0.0, 1.0, BEND_COLS)
    for i, u in enumerate(np.linspace(0.0, U_MAX, BEND_ROWS)):
        a, mx, mz, sxx, syy, szz, sxz = transfer_moments(model, mus, u / (1.0 - u), second=True)
        beta = np.arctan2(mx, mz)
        beta[-1] = 0.0                              # along N at mu = 1 by symmetry
        out[i, :, 0] = beta
        out[i, :, 1:4] = np.stack(band2_coefficients(a, beta, sxx, syy, szz, sxz), axis=-1)
        out[i, :, 4] = a
    out[:, -1, 2:4] = 0.0                           # mu = 1: T is zonal about N, no t-dependence
    out.setflags(write=False)
    return out


def bend_table(model: str) -> np.ndarray:
    """The bend table of one diffuse model: float32 (BEND_ROWS, BEND_COLS, 4) of (beta, k_N, k_t, k_c) (module
    docstring); beta = 0 exactly at mu = 1 (the moment lies along N there by symmetry). Read-only, cached."""
    out = _block(model)[..., :4].astype(np.float32)
    out.setflags(write=False)
    return out


def bend_albedo(model: str) -> np.ndarray:
    """The quadrature's Eq 26 albedo per unit rho, (BEND_ROWS, BEND_COLS) float64: the check of the table's
    integration against each model's closed form (not in the texture: the shader evaluates the closed form)."""
    return _block(model)[..., 4]


def bent_models() -> tuple[str, ...]:
    """The models with a block in the table, in declaration order (lookdev.registry.models.bent_models)."""
    from ..registry.models import bent_models as declared

    return declared()


BENT_MODELS = bent_models()   # the shipped declarations' (a registry extended later: call bent_models())


@functools.lru_cache(maxsize=1)
def table() -> np.ndarray:
    """The one texture of every model's bend table (sampler t_bend): the BENT_MODELS blocks of BEND_ROWS rows
    stacked in that order, float32 (len(BENT_MODELS) BEND_ROWS, BEND_COLS, 4). Read-only, cached."""
    out = np.concatenate([bend_table(m) for m in bent_models()], axis=0)
    out.setflags(write=False)
    return out


def bend_lookup(model: int, x, sigma) -> np.ndarray:
    """beta at (x = N.E, sigma) in block `model` of `table()`, bilinear between texel centres inside the block
    (the GLSL bend_lookup; the row coordinate of the block's last row is an integer, so its neighbour below gets
    weight 0)."""
    return _lookup(model, x, sigma)[..., 0]


def band2_lookup(model: int, x, sigma) -> np.ndarray:
    """(k_N, k_t, k_c) at (x = N.E, sigma) in block `model` of `table()`, as `bend_lookup` (the GLSL band2_lookup).
    -> (..., 3)"""
    return _lookup(model, x, sigma)[..., 1:4]


def _lookup(model: int, x, sigma) -> np.ndarray:
    rows = len(bent_models()) * BEND_ROWS
    y = (model * BEND_ROWS + np.clip(sigma_to_row(sigma), 0.0, 1.0) * (BEND_ROWS - 1)) / (rows - 1)
    return table_lookup(table(), np.clip(np.asarray(x, np.float64), 0.0, 1.0), y)


def _n(x) -> int:
    return len(np.atleast_1d(x))


# -- the `bend` operation of the diffuse models (lookdev/registry/models.py): beta(N.E, sigma) ---------------------------
def no_bend(x):
    """Lambert, and every sh_diffuse value but `bent`: no bend (the lookup stays along N)."""
    return np.zeros(_n(x))


@reads_config
def diffuse_bend(cfg, x, sigma):
    """The chosen model's beta(N.E, sigma): its block (DIFFUSE_BEND_BLOCK) of the bend table."""
    block = bent_models().index(cfg.diffuse) if cfg.diffuse in bent_models() else 0
    return np.broadcast_to(bend_lookup(block, x, sigma), (_n(x),)) * 1.0


# -- the `band2` operation: (k_N, k_t, k_c)(N.E, sigma) ------------------------------------------------------------------
def no_band2(x):
    """Lambert, and every sh_diffuse value but `bent`: no band-2 correction."""
    return np.zeros((_n(x), 3))


@reads_config
def diffuse_band2(cfg, x, sigma):
    """The chosen model's (k_N, k_t, k_c)(N.E, sigma): its block (DIFFUSE_BEND_BLOCK) of the bend table."""
    block = bent_models().index(cfg.diffuse) if cfg.diffuse in bent_models() else 0
    return np.broadcast_to(band2_lookup(block, x, sigma), (_n(x), 3)) * 1.0


def band2_correction(N, E, k, band2) -> np.ndarray:
    """pi int L R: the band-2 part of what the bent read misses (module docstring, "Band 2"),
    k_N E_2(N) + k_t E_2(t) + k_c (E_2(p) - E_2(q)), p, q = (t +- N)/sqrt 2, t the unit tangential part of E; only
    k_N E_2(N) where E is along N (|E - (N.E) N| <= EPS: no tangent, and k_t = k_c = 0 there). N, E unit (n, 3);
    k (n, 3); band2(directions (m, 3)) -> the SH irradiance band 2 E_2 (m, 3). -> (n, 3)"""
    N, E = np.asarray(N, np.float64), np.asarray(E, np.float64)
    et = E - np.sum(N * E, axis=-1, keepdims=True) * N
    length = np.linalg.norm(et, axis=-1, keepdims=True)
    has_t = length > EPS
    t = np.where(has_t, et / np.maximum(length, EPS), 0.0)
    p, q = (t + N) * np.sqrt(0.5), (t - N) * np.sqrt(0.5)
    n = len(N)
    e2 = np.asarray(band2(np.concatenate([N, np.where(has_t, t, N), np.where(has_t, p, N), np.where(has_t, q, N)])),
                    np.float64).reshape(4, n, 3)
    k = np.asarray(k, np.float64)
    tangential = k[:, 1:2] * e2[1] + k[:, 2:3] * (e2[2] - e2[3])
    return k[:, 0:1] * e2[0] + np.where(has_t, tangential, 0.0)


def _model_bend(index: int, model: str):
    def bend(x, sigma):
        return np.broadcast_to(bend_lookup(index, x, sigma), (_n(x),)) * 1.0
    bend.__name__ = f"{model}_bend"
    bend.__doc__ = f"beta(N.E, sigma) of {model} from its block of the bend table (module docstring)."
    return bend


for _index, _model in enumerate(BENT_MODELS):
    globals()[f"{_model}_bend"] = _model_bend(_index, _model)
del _index, _model


def bent_normal(N, E, bend) -> np.ndarray:
    """D = cos(beta) N + sin(beta) t, t the unit tangential part of E (E - (N.E) N); D = N where beta = 0 or E is
    along N. N, E unit (n, 3); bend (n,). -> (n, 3)"""
    N, E = np.asarray(N, np.float64), np.asarray(E, np.float64)
    bend = np.broadcast_to(np.asarray(bend, np.float64), (len(N),))
    et = E - np.sum(N * E, axis=-1, keepdims=True) * N
    length = np.linalg.norm(et, axis=-1, keepdims=True)
    d = np.cos(bend)[:, None] * N + np.sin(bend)[:, None] * et / np.maximum(length, EPS)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return np.where((bend == 0.0)[:, None], N, d)

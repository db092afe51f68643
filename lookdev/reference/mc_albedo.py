"""The directional albedo of a configuration's BRDF, the exact integral of the Monte Carlo reference's second
control variate (lookdev/reference/montecarlo.py):

    a(E) = integral over the hemisphere of N of material_direct(N, L, E) dL      (f_r (N.L), radiance 1)

For an isotropic BRDF a depends on E through mu = N.E only, so it is tabulated once per configuration over the
points' range of mu and read back with 4-point Lagrange (cubic) interpolation; `albedo_direct` evaluates the same
quadrature at any mu (the tests compare the two and both against a brute-force sum).

Quadrature (deterministic; float64 Gauss-Legendre on pieces where the integrand is smooth). Half-vector coordinates
around N = +z with E = (sin t_E, 0, mu): h = (sin t cos phi, sin t sin phi, cos t), L = 2 (E.h) h - E, and the
Jacobian of the reflection dL = 4 (E.h) dh (Walter et al. 2007, Eq 14), dh = sin t dt dphi. Then

    N.L = 2 (E.h) cos t - mu = A sin 2t + mu cos 2t,    A = sin t_E cos phi,

so N.L > 0 exactly for t < t_max(phi) = pi/4 + atan2(A, mu)/2 (and there E.h > mu / (2 cos t) > 0): the horizon is
the end of the t range, not a cut through a cell. N.L = N.E again at t = atan2(A, mu) where A > 0, the kink of
max(N.L, N.E) in the Gotanda specular's denominator (Gotanda 2012, Eq 1): a panel edge. The other edges follow the
lobe: t = w 2^k, w = 1/sqrt(s + 1) the angular width of (n.h)^s, for every Blinn-Phong power the program has, so a
sharp lobe and a wide tail are both resolved. In phi the integrand is even and 2 pi periodic: the trapezoid rule
over [0, pi].
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

GAUSS_NODES = 12          # Gauss-Legendre nodes per t panel
PHI_NODES = 96            # trapezoid intervals over [0, pi]
TABLE_NODES = 128         # mu nodes of the table (interpolation error below 1e-6 of the albedo: tests)
_GL = np.polynomial.legendre.leggauss(GAUSS_NODES)


def _edges(powers, mu: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Sorted panel edges in t, (len(mu), len(phi), K): 0, the lobe widths' octaves, the kink, t_max (clipped)."""
    mu = mu[:, None]
    a = np.sqrt(np.maximum(1.0 - mu * mu, 0.0)) * np.cos(phi)[None, :]
    t_max = np.pi / 4.0 + np.arctan2(a, mu) / 2.0
    kink = np.maximum(np.arctan2(a, mu), 0.0)
    octaves = []
    for s in powers:
        w = 1.0 / np.sqrt(float(s) + 1.0)
        octaves += [w * 2.0 ** k for k in range(-3, 8) if w * 2.0 ** k < np.pi / 2.0]
    fixed = np.broadcast_to(np.array(sorted(octaves)), t_max.shape + (len(octaves),))
    edges = np.concatenate([np.zeros(t_max.shape + (1,)), fixed, kink[..., None], t_max[..., None]], axis=-1)
    return np.sort(np.minimum(edges, t_max[..., None]), axis=-1)


def albedo_direct(cfg, params: dict, mu: np.ndarray, powers=(64.0,), phi_nodes: int = PHI_NODES,
                  gauss_nodes: int = GAUSS_NODES) -> np.ndarray:
    """a(mu) (module docstring), (len(mu), 3) float64: the quadrature at each mu, material_direct by its numpy twin
    (`lookdev.shading.model.direct`). powers: the Blinn-Phong powers whose lobe widths place the panel edges."""
    from ..shading.model import direct

    cfg = replace(cfg, has_env=False, light_count=1)
    mu = np.clip(np.atleast_1d(np.asarray(mu, np.float64)), 1e-6, 1.0)
    x, wx = (_GL if gauss_nodes == GAUSS_NODES else np.polynomial.legendre.leggauss(gauss_nodes))
    phi = np.linspace(0.0, np.pi, phi_nodes + 1)
    w_phi = np.full(phi_nodes + 1, np.pi / phi_nodes)
    w_phi[[0, -1]] *= 0.5
    edges = _edges(powers, mu, phi)                                  # (M, F, K)
    lo, hi = edges[..., :-1], edges[..., 1:]
    t = (lo + hi)[..., None] / 2.0 + (hi - lo)[..., None] / 2.0 * x  # (M, F, K-1, G)
    wt = (hi - lo)[..., None] / 2.0 * wx
    st, ct = np.sin(t), np.cos(t)
    cp, sp = np.cos(phi)[None, :, None, None], np.sin(phi)[None, :, None, None]
    h = np.stack(np.broadcast_arrays(st * cp, st * sp, ct), axis=-1)
    E = np.stack([np.sqrt(1.0 - mu * mu), np.zeros_like(mu), mu], axis=-1)[:, None, None, None, :]
    eh = np.sum(E * h, axis=-1)
    L = 2.0 * eh[..., None] * h - E
    shape = L.shape[:-1]
    n = int(np.prod(shape))
    N = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (n, 3))
    f = np.asarray(direct(cfg, {k: np.asarray(v, np.float64) for k, v in params.items()}, N, L.reshape(n, 3),
                          np.broadcast_to(E, L.shape).reshape(n, 3)), np.float64).reshape(shape + (3,))
    jac = 4.0 * eh * st * wt * w_phi[None, :, None, None]
    return 2.0 * np.einsum("mfkg,mfkgc->mc", jac, f)


class AlbedoTable:
    """a(mu) over [mu_lo, 1] on TABLE_NODES uniform nodes, read with 4-point Lagrange interpolation."""

    def __init__(self, cfg, params: dict, mu_lo: float, powers=(64.0,), nodes: int = TABLE_NODES):
        self.lo = float(np.clip(mu_lo, 1e-6, 0.999))
        self.step = (1.0 - self.lo) / (nodes - 1)
        grid = self.lo + self.step * np.arange(nodes)
        values = []
        for chunk in np.array_split(grid, max(len(grid) // 48, 1)):    # bounded memory
            values.append(albedo_direct(cfg, params, np.clip(chunk, 1e-6, 1.0), powers))
        self.grid, self.values = grid, np.concatenate(values)

    def __call__(self, mu: np.ndarray) -> np.ndarray:
        mu = np.asarray(mu, np.float64)
        if np.any(mu < self.lo - 1e-9) or np.any(mu > 1.0 + 1e-9):
            raise ValueError(f"N.E outside the albedo table's range [{self.lo:.4g}, 1]")
        x = (np.clip(mu, self.lo, 1.0) - self.lo) / self.step
        i = np.clip(np.floor(x).astype(int) - 1, 0, len(self.grid) - 4)
        u = x - i                              # the stencil i..i+3 around x (one-sided at the ends)
        nodes = np.arange(4.0)
        out = np.zeros(mu.shape + (3,))
        for j in range(4):
            others = [k for k in range(4) if k != j]
            weight = np.prod([(u - nodes[k]) / (nodes[j] - nodes[k]) for k in others], axis=0)
            out += weight[..., None] * self.values[i + j]
        return out


_TABLES: dict = {}


def albedo_table(cfg, params: dict, mu_lo: float, powers) -> AlbedoTable:
    """The table for (configuration, parameters, powers), shared by every environment (the albedo does not depend
    on the environment); a new one only where the points reach below the cached table's range."""
    key = (cfg, repr(sorted(params.items())), tuple(float(s) for s in powers))
    table = _TABLES.get(key)
    if table is None or mu_lo < table.lo - 1e-9:
        if len(_TABLES) > 64:
            _TABLES.clear()
        table = _TABLES[key] = AlbedoTable(cfg, params, min(mu_lo, 0.05), powers)
    return table

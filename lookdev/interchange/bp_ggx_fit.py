"""The Eq 1 Blinn-Phong lobe as a GGX roughness, by a fit of the lobe (tabulated), and its inverse.

Gotanda 2010 Eq 1 (the paper's single-layer and coat lobe, exact normalisation, Fresnel left out):

    g_bp(L; E)  = K(s) (n.h)^s N.L / max(N.L, N.E),     K(s) = (s + 2) / (4 pi (2 - 2^(-s/2)))

and GGX (Walter et al. 2007 Eq 33 with Heitz 2014's height-correlated Smith term, alpha = r^2; the lobe of
lookdev/shading/ggx.py, Fresnel left out):

    g_ggx(L; E) = D(h; alpha) V(N.L, N.E; alpha) N.L

Both carry the same Schlick factor on L.h, so the Fresnel term cancels out of the comparison. The fitted
roughness of a shininess s minimises the relative L2 difference of the projected lobes over the hemisphere of
light directions, averaged over view directions with the projected-solid-angle weight mu dmu:

    err(r; s) = sum_mu w_mu int (g_bp - g_ggx)^2 dL / sum_mu w_mu int g_bp^2 dL

The integral runs over half vectors h (dL = 4 |E.h| dw_h, L = reflect(-E, h)), log-spaced in the polar angle
from a thousandth of the lobe's width to pi/2 (so the s = 1e5 lobe and the broad tails of GGX are both
resolved), 48 azimuths over [0, pi] (the lobes are symmetric about the plane of incidence) and 8 Gauss-Legendre
view cosines in [0.05, 1]. The minimum is found by golden-section search in r on [R_LO, 1] (err is unimodal
there: checked on a 200-point scan by `python -m lookdev.interchange.bp_ggx_fit --check`).

The shipped table (bp_ggx_fit.json beside this file) is written by `python -m lookdev.interchange.bp_ggx_fit
--write` and tested against a fresh fit of some of its rows (tests/interchange/test_interchange_fit.py). It also holds, per
row, the residual err at the fit and at Walter's width match r = (2 / (s + 2))^(1/4) (s = 2/alpha^2 - 2,
Walter et al. 2007 section 5.2), so the report can say how far each is from the Blinn-Phong lobe.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np

TABLE_PATH = Path(__file__).with_name("bp_ggx_fit.json")
S_MAX = 1.0e5
R_LO = 0.03                  # below GGX's alpha floor (ggx.ALPHA_MIN = 1e-3, r = 0.0316) nothing changes
N_THETA, N_PHI, N_MU = 400, 48, 8
GOLDEN_STEPS = 48
NORMALIZATIONS = ("exact", "linear")


def shininess_grid() -> np.ndarray:
    """The table's shininess values: 0, then 64 log-spaced values from 0.25 to S_MAX."""
    return np.concatenate([[0.0], np.geomspace(0.25, S_MAX, 64)])


def walter_roughness(s):
    """Walter et al. 2007 section 5.2's width match s = 2/alpha^2 - 2, alpha = r^2: r = (2/(s+2))^(1/4)."""
    return (2.0 / (np.asarray(s, np.float64) + 2.0)) ** 0.25


def _norm(s: float, normalization: str) -> float:
    from ..shading.specular import bp_norm_exact, bp_norm_linear

    return float(bp_norm_exact(s) if normalization == "exact" else bp_norm_linear(s))


class _Quadrature:
    """Half-vector nodes and weights for one lobe width (module docstring)."""

    def __init__(self, s: float):
        width = math.sqrt(2.0 / (s + 2.0))
        theta = np.geomspace(1.0e-3 * width, 0.5 * np.pi, N_THETA)
        w_theta = np.gradient(theta)                     # trapezoid-like spacing of the log grid
        phi = (np.arange(N_PHI) + 0.5) * np.pi / N_PHI
        x, w = np.polynomial.legendre.leggauss(N_MU)
        mu = 0.05 + 0.475 * (x + 1.0)
        w_mu = 0.475 * w * mu                            # projected solid angle: mu dmu
        th, ph = np.meshgrid(theta, phi, indexing="ij")
        h = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
        dw_h = (np.sin(th) * w_theta[:, None] * (2.0 * np.pi / N_PHI)).reshape(-1)   # both halves of phi
        self.rows = []
        for m, wm in zip(mu, w_mu):
            e = np.array([math.sqrt(1.0 - m * m), 0.0, m])
            eh = h @ e
            nl = 2.0 * eh * h[:, 2] - m
            ok = (nl > 0.0) & (eh > 0.0)
            self.rows.append((wm, m, h[ok, 2], nl[ok], 4.0 * eh[ok] * dw_h[ok]))

    def bp(self, s: float, normalization: str):
        k = _norm(s, normalization)
        return [k * np.power(nh, s) * nl / np.maximum(nl, m) for _, m, nh, nl, _ in self.rows]

    def ggx(self, r: float):
        from ..shading.ggx import ggx_alpha, ggx_d, ggx_visibility

        a = float(ggx_alpha(r))
        return [ggx_d(nh, 1.0 - nh * nh, a) * ggx_visibility(nl, m, a) * nl for _, m, nh, nl, _ in self.rows]

    def error(self, g_bp, r: float) -> float:
        num = den = 0.0
        for (wm, _, _, _, dl), b, g in zip(self.rows, g_bp, self.ggx(r)):
            num += wm * float(np.sum((b - g) ** 2 * dl))
            den += wm * float(np.sum(b * b * dl))
        return num / den


def fit_row(s: float, normalization: str = "exact") -> dict:
    """The fitted roughness of shininess `s` and the residuals at the fit and at Walter's match."""
    q = _Quadrature(s)
    g_bp = q.bp(s, normalization)
    lo, hi = R_LO, 1.0
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = q.error(g_bp, a), q.error(g_bp, b)
    for _ in range(GOLDEN_STEPS):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - ratio * (hi - lo)
            fa = q.error(g_bp, a)
        else:
            lo, a, fa = a, b, fb
            b = lo + ratio * (hi - lo)
            fb = q.error(g_bp, b)
    r = 0.5 * (lo + hi)
    walter = float(walter_roughness(s))
    return {"shininess": float(s), "roughness": r, "err_fit": q.error(g_bp, r),
            "err_walter": q.error(g_bp, max(walter, R_LO))}


@functools.lru_cache(maxsize=1)
def table() -> dict:
    """The shipped table: {"exact": [rows], "linear": [rows]} (rows as `fit_row`)."""
    try:
        data = json.loads(TABLE_PATH.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise RuntimeError(f"the Blinn-Phong to GGX fit table {TABLE_PATH} is missing or broken ({exc}); "
                           "rebuild it with `python -m lookdev.interchange.bp_ggx_fit --write`") from None
    return data


def _columns(normalization: str) -> tuple[np.ndarray, np.ndarray]:
    rows = table()[normalization]
    return (np.array([row["shininess"] for row in rows]), np.array([row["roughness"] for row in rows]))


def _log_s(s):
    return np.log1p(np.asarray(s, np.float64))


def roughness_of_shininess(s, normalization: str = "exact"):
    """GGX roughness fitted to the Eq 1 lobe of shininess s (interpolated in log(1 + s) between table rows)."""
    ss, rr = _columns(normalization)
    return np.interp(_log_s(np.clip(s, 0.0, S_MAX)), _log_s(ss), rr)


def shininess_of_roughness(r, normalization: str = "exact"):
    """The inverse of `roughness_of_shininess` (the fitted r decreases with s): the shininess whose fitted
    roughness is r; r above the table's largest fitted value gives 0, below its smallest gives S_MAX."""
    ss, rr = _columns(normalization)
    order = np.argsort(rr)
    x = np.interp(np.asarray(r, np.float64), rr[order], _log_s(ss)[order])
    return np.expm1(x)


def build() -> dict:
    out = {}
    for normalization in NORMALIZATIONS:
        out[normalization] = [fit_row(float(s), normalization) for s in shininess_grid()]
    return out


def main(argv: list[str]) -> int:
    if "--write" in argv:
        from ..io.atomic import write_text_atomic

        data = build()
        write_text_atomic(TABLE_PATH, json.dumps(data, indent=1) + "\n")
        print(f"wrote {TABLE_PATH}: {sum(len(v) for v in data.values())} rows")
        return 0
    if "--check" in argv:
        for s in (0.0, 4.0, 64.0, 4096.0):
            q = _Quadrature(s)
            g = q.bp(s, "exact")
            errs = np.array([q.error(g, r) for r in np.linspace(R_LO, 1.0, 200)])
            minima = int(np.sum((errs[1:-1] < errs[:-2]) & (errs[1:-1] < errs[2:])))
            print(f"s = {s:g}: {minima} interior local minima of err over r (1 expected, or 0 at an end)")
        return 0
    print("usage: python -m lookdev.interchange.bp_ggx_fit --write | --check")
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

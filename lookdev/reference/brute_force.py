"""Brute-force image-based lighting: every environment texel summed, independent of the renderer's IBL code.

For shading points (N, E) and a latlong environment L (piecewise constant per texel, docs/conventions.md mapping,
each texel a point at its centre with its exact solid angle Omega_t):

    irradiance     E(N)          = sum_t L_t max(0, N.w_t) Omega_t                    (clamped-cosine convolution)
    Blinn-Phong    (A(N,E), B(N,E)) = sum_t L_t lobe(N, w_t, E) ((1 - m^5), m^5) Omega_t,  m = 1 - w_t.h
                   with lobe = K(s) (n.h)^s N.L / max(N.L, N.E) the Eq 1 specular (Gotanda 2010) without its
                   Fresnel factor, so the Eq 1 integral with Schlick's F0 + (1 - F0) m^5 is  F0 A + B.

Arithmetic is float32 (the sums are points x texels) except |L + E|^2 = 2 + 2 L.E, float64: it cancels where
L ~ -E, which is the mirror direction of a grazing eye, where a sun's reflection is brightest.

Any declared lobe (`lobe`, lookdev/registry/models.py SPECULAR): the sum of sum_t L_t f N.L Omega_t with f N.L the
lobe's own `radiance` operation (its numpy twin), evaluated with F0 = 1 and F0 = 0 for A + B and B (Schlick's
Fresnel is affine in F0); each point at the downsampling of the Phong power the lobe's `env` operation reads, the
texels near the peak as sub-cells where its half-vector pdf (`pdf_h`) is above NEAR_RATIO of its peak. The
Blinn-Phong and GGX sums above are its hand-vectorised float32 cases (culling for Blinn-Phong).

This is the measure the image-based lighting tiers are held to (benchmarks/bench_ibl.py). It shares nothing with
the GLSL or the SH / prefilter / AmbientBRDF code: no table, no projection, no mip chain.

Cost control, each to a stated bound:
  * downsampling: the sums run on the environment box-downsampled (flux-preserving, weighted by exact solid
    angles) to the coarsest power-of-two width with TEXELS_PER_LOBE texels across the lobe's narrow axis (the
    cosine lobe 1 radian, capped at DIFFUSE_FACTOR; the reflected Blinn-Phong lobe 2/sqrt(s) radians in the plane
    of incidence and 2 N.E/sqrt(s) across it: L = 2 (E.h) h - E moves by 2 (E.h) dh for a half vector tilted out
    of the plane, and E.h ~ N.E near the mirror direction), so each shading point is summed at the factor its own
    N.E allows. A box of a sixth of the lobe adds a variance of 1/432 of the lobe's: measured on the sunny city
    environment against the full resolution, 0.06% (irradiance, factor 4). A factor from the in-plane width
    alone (2/sqrt(s)) was 5.3% (f0 = 0.04) and 2.9% (f0 = 1) off at N.E < 0.6 on sunset at s = 512.
  * sub-cells: where even the full resolution has fewer than TEXELS_PER_LOBE texels across the lobe's narrow
    axis (a sharp lobe at grazing, GGX at low roughness), each texel near the lobe's peak is summed as k x k
    sub-cells of its own radiance (the piecewise-constant environment), k the power of two up to MAX_SUBCELLS
    that restores TEXELS_PER_LOBE cells across: a point per texel would weigh a texel by the lobe at its centre
    where the lobe varies across the texel. Near the peak: Blinn-Phong's culling cone (below); GGX the cone where
    D falls below GGX_NEAR_RATIO of its peak; beyond it the lobe is smooth over a texel and the texel's centre
    stands for it. tests/reference/test_ibl_reference.py checks the quadrature against one twice as fine.
  * culling: for a group of points whose reflection vectors lie within delta of their mean R, a texel w with
    angle(w, R) > delta + 2 theta_c is skipped, where (cos theta_c)^s = CULL_RATIO. Exact: reflecting E about two
    half vectors h1, h2 gives directions at most 2 angle(h1, h2) apart (the two reflections compose to a rotation
    by twice the angle between h1 and h2), so such a texel has angle(h, N) > theta_c and (n.h)^s < CULL_RATIO.
"""

from __future__ import annotations

import math

import numpy as np

from ..environment import latlong

CULL_RATIO = 1e-8        # (n.h)^s below this is left out of the specular sum
TEXELS_PER_LOBE = 6      # environment texels per reflected-lobe width (2/sqrt(s) radians) in the specular sum
DIFFUSE_FACTOR = 4       # downsampling of the irradiance sum (40 texels across the cosine lobe at 1024 wide)
GROUP = 64               # shading points per culling group
MAX_SUBCELLS = 8         # sub-cells per texel side at most (module docstring)
MAX_PAIRS = 4_000_000    # points x texels (or cells) per array: 16 MB in float32
GGX_NEAR_RATIO = 1e-4    # GGX: texels where D(h) > this fraction of D's peak are summed as sub-cells
NEAR_RATIO = 1e-4        # any lobe: texels where its pdf_h > this fraction of its peak are summed as sub-cells
LOBE_PAIRS = 500_000     # points x texels per evaluation of a declared lobe's float64 twin (a few 12 MB arrays)


def _texels(radiance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(directions (n, 3), radiance x solid angle (n, 3)) of every texel, float64."""
    h, w, _ = radiance.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    omega = np.repeat(latlong.texel_solid_angles(h, w), w)
    return dirs, np.asarray(radiance, np.float64).reshape(-1, 3) * omega[:, None]


def _dots(vectors: np.ndarray, dirs_t: np.ndarray) -> np.ndarray:
    """vectors (m, 3) . texel directions given as rows (3, n) -> (m, n) float32, as three multiply-adds (a
    matrix product with an inner dimension of 3 is several times slower in BLAS)."""
    v = vectors.astype(np.float32)
    out = v[:, 0:1] * dirs_t[0][None, :]
    out += v[:, 1:2] * dirs_t[1][None, :]
    out += v[:, 2:3] * dirs_t[2][None, :]
    return out


def irradiance(radiance: np.ndarray, normals: np.ndarray, chunk: int = 96) -> np.ndarray:
    """Clamped-cosine irradiance E(N) = sum_t L_t max(0, N.w_t) Omega_t (Ramamoorthi and Hanrahan 2001, Eq 1's
    E(n) before any SH projection), for unit normals (n, 3) -> (n, 3) float64; on the environment downsampled by
    DIFFUSE_FACTOR."""
    dirs, flux = _texels(latlong.downsample(radiance, _factor(radiance.shape[1], DIFFUSE_FACTOR)))
    dirs_t, flux32 = np.ascontiguousarray(dirs.T, np.float32), flux.astype(np.float32)
    normals = np.asarray(normals, np.float64)
    out = np.empty((len(normals), 3))
    for i in range(0, len(normals), chunk):
        cos = _dots(normals[i:i + chunk], dirs_t)
        np.maximum(cos, 0.0, out=cos)
        out[i:i + chunk] = (cos @ flux32).astype(np.float64)
    return out


def _factor(width: int, most: int) -> int:
    """The largest power of two <= most that divides width."""
    f = 1
    while 2 * f <= most and width % (2 * f) == 0:
        f *= 2
    return f


def bp_norm_exact(s: float) -> float:
    """Eq 1 exact normalisation (Gotanda 2010): K(s) = (s + 2) / (4 pi (2 - 2^(-s/2)))."""
    return (s + 2.0) / (4.0 * math.pi * (2.0 - 2.0 ** (-0.5 * s)))


def specular_downsample_factor(width: int, s: float, n_dot_e: float = 1.0) -> int:
    """The largest power-of-two factor that keeps TEXELS_PER_LOBE texels across the reflected lobe's narrow axis,
    2 N.E / sqrt(s) (module docstring)."""
    lobe = 2.0 * min(max(n_dot_e, 1e-4), 1.0) / math.sqrt(max(s, 1e-6))
    factor = 1
    while width % (2 * factor) == 0 and (2.0 * math.pi / (width / (2 * factor))) <= lobe / TEXELS_PER_LOBE:
        factor *= 2
    return factor


def specular_subcells(width: int, s: float, n_dot_e: float = 1.0) -> int:
    """Sub-cells per texel side at full resolution: the smallest power of two (at most MAX_SUBCELLS) with
    TEXELS_PER_LOBE cells across the reflected lobe's narrow axis 2 N.E / sqrt(s) (module docstring)."""
    lobe = 2.0 * min(max(n_dot_e, 1e-4), 1.0) / math.sqrt(max(s, 1e-6))
    k = 1
    while k < MAX_SUBCELLS and 2.0 * math.pi / (width * k) > lobe / TEXELS_PER_LOBE:
        k *= 2
    return k


def subcells(radiance: np.ndarray, index: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(directions (m, 3), radiance x solid angle (m, 3)) of the k x k sub-cells of the texels at flat indices
    `index` of a latlong image: each cell at its own centre with its exact solid angle (2 pi / (w k))
    (cos theta_top - cos theta_bottom), the texel's radiance throughout (piecewise constant). k = 1: the texels."""
    h, w, _ = radiance.shape
    j, i = np.divmod(np.asarray(index, np.int64), w)
    frac = (np.arange(k) + 0.5) / k
    u = (i[:, None, None] + frac[None, None, :]) / w                              # (n, 1, k)
    v = (j[:, None, None] + frac[None, :, None]) / h                              # (n, k, 1)
    edges = np.cos(np.pi * (j[:, None] + np.arange(k + 1)[None, :] / k) / h)      # (n, k + 1)
    omega = (2.0 * np.pi / (w * k)) * (edges[:, :-1] - edges[:, 1:])              # (n, k) per cell row
    dirs = latlong.dir_from_uv(u, v).reshape(-1, 3)
    flux = (np.asarray(radiance, np.float64).reshape(-1, 3)[index][:, None, None, :]
            * omega[:, :, None, None] * np.ones((1, 1, k, 1))).reshape(-1, 3)
    return dirs, flux


def _parts(idx: np.ndarray, texels: int) -> list[np.ndarray]:
    """idx split into parts of at most MAX_PAIRS / texels points (the arrays are points x texels)."""
    return np.array_split(idx, max(1, math.ceil(len(idx) * texels / MAX_PAIRS)))


def cull_angle(s: float) -> float:
    """theta_c with (cos theta_c)^s = CULL_RATIO: beyond it the Blinn-Phong power is negligible."""
    return math.acos(min(1.0, math.exp(math.log(CULL_RATIO) / max(s, 1e-6))))


def _groups(reflections: np.ndarray, margin: float | None = None) -> list[np.ndarray]:
    """Index groups of about GROUP nearby reflection vectors: latlong strips of equal count, each cut along u.
    With a margin (the lobe's cone around each vector), a group is halved along its widest axis where that
    shrinks the work of its cones by a tenth or more (points x the cone's solid angle, the cone the group's
    spread + margin): sparse points would otherwise widen a group's cone to the whole sphere."""
    u, v = latlong.uv_from_dir(reflections)
    strips = max(1, int(math.ceil(math.sqrt(len(u) / GROUP))))
    todo = []
    for strip in np.array_split(np.argsort(v, kind="stable"), strips):
        ordered = strip[np.argsort(u[strip], kind="stable")]
        todo += [ordered[i:i + GROUP] for i in range(0, len(ordered), GROUP)]
    if margin is None:
        return todo

    def work(idx):
        return len(idx) * (1.0 - math.cos(min(_spread(reflections[idx]) + margin, math.pi)))

    out = []
    while todo:
        idx = todo.pop()
        if len(idx) > 1:
            axis = int(np.argmax(np.ptp(reflections[idx], axis=0)))
            ordered = idx[np.argsort(reflections[idx, axis], kind="stable")]
            halves = [ordered[:len(idx) // 2], ordered[len(idx) // 2:]]
            if work(halves[0]) + work(halves[1]) < 0.9 * work(idx):
                todo += halves
                continue
        out.append(idx)
    return out


def _spread(R: np.ndarray) -> float:
    """The largest angle between unit vectors R (m, 3) and their normalised mean."""
    mean = R.mean(axis=0)
    mean /= max(np.linalg.norm(mean), 1e-12)
    return float(np.arccos(np.clip(R @ mean, -1.0, 1.0)).max())


def blinn_phong(radiance: np.ndarray, normals: np.ndarray, eyes: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B), each (n, 3): the Eq 1 specular integral (Gotanda 2010) of the environment at each (N, E) is
    F0 A + B with Schlick's Fresnel. Normals and eyes unit (n, 3); N.E is clamped to >= 1e-4 (the renderer's
    back-facing policy, equations.md section 7). Each point is summed at the downsampling its N.E allows."""
    N = np.asarray(normals, np.float64)
    E = np.asarray(eyes, np.float64)
    return _by_downsampling(radiance, N, E, s, lambda small, sel, k: _blinn_phong_at(small, N[sel], E[sel], s, k))


def _by_downsampling(radiance: np.ndarray, N: np.ndarray, E: np.ndarray, s: float,
                     sum_at) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of every point, each summed at the downsampling its N.E allows for a lobe of Phong width s
    (specular_downsample_factor), or at full resolution with the sub-cells it needs (specular_subcells):
    sum_at(small, sel, k) gives the (A, B) of the points sel on the environment small with k x k sub-cells."""
    w = radiance.shape[1]
    ne = np.sum(N * E, axis=1)
    factors = np.array([specular_downsample_factor(w, s, x) for x in ne], np.int64)
    cells = np.array([specular_subcells(w, s, x) if f == 1 else 1 for f, x in zip(factors, ne)], np.int64)
    A = np.zeros((len(N), 3))
    B = np.zeros((len(N), 3))
    for factor, k in sorted(set(zip(factors.tolist(), cells.tolist()))):
        sel = np.nonzero((factors == factor) & (cells == k))[0]
        A[sel], B[sel] = sum_at(latlong.downsample(radiance, int(factor)), sel, int(k))
    return A, B


def _blinn_phong_at(small: np.ndarray, N: np.ndarray, E: np.ndarray, s: float,
                    cells: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """`blinn_phong` of the points (N, E) on one (downsampled) environment, the texels in each group's cone as
    cells x cells sub-cells."""
    dirs, flux = _texels(small)
    dirs32, flux32 = dirs.astype(np.float32), flux.astype(np.float32)
    n_dot_e = np.sum(N * E, axis=1)
    R = 2.0 * n_dot_e[:, None] * N - E            # the reflection of E about N (the culling centre)
    R /= np.maximum(np.linalg.norm(R, axis=1, keepdims=True), 1e-12)
    ne_all = np.maximum(n_dot_e, 1e-4)
    k = np.float32(bp_norm_exact(s))
    theta_c = cull_angle(s)
    A = np.zeros((len(N), 3))
    B = np.zeros((len(N), 3))
    # with sub-cells every texel of a group's cone is cells^2 cells: the groups' cones kept small
    for idx in _groups(R, 2.0 * theta_c if cells > 1 else None):
        mean = R[idx].mean(axis=0)
        mean /= max(np.linalg.norm(mean), 1e-12)
        spread = float(np.arccos(np.clip(R[idx] @ mean, -1.0, 1.0)).max())
        cone = spread + 2.0 * theta_c
        keep = np.arange(len(dirs)) if cone >= math.pi else np.nonzero(dirs @ mean > math.cos(cone))[0]
        if cells > 1:
            cd, cf = subcells(small, keep, cells)
            d, f, d64 = np.ascontiguousarray(cd.T, np.float32), cf.astype(np.float32), np.ascontiguousarray(cd.T)
        else:
            d, f = np.ascontiguousarray(dirs32[keep].T), flux32[keep]
            d64 = np.ascontiguousarray(dirs[keep].T)
        for sub in _parts(idx, d.shape[1]):
            n32, e32 = N[sub].astype(np.float32), E[sub].astype(np.float32)
            ne = ne_all[sub].astype(np.float32)[:, None]
            nl = _dots(n32, d)
            # |L + E| = sqrt(2 + 2 L.E); n.h = (N.L + N.E) / |L + E|; L.h = |L + E| / 2. In place: the arrays are
            # points x texels
            # 2 + 2 L.E in float64: it cancels where L ~ -E, the mirror direction of a grazing eye
            el = E[sub][:, 0:1] * d64[0][None, :]
            el += E[sub][:, 1:2] * d64[1][None, :]
            el += E[sub][:, 2:3] * d64[2][None, :]
            el *= 2.0
            el += 2.0
            np.maximum(el, 1e-30, out=el)
            length = np.sqrt(el).astype(np.float32)
            del el
            lobe = nl + np.sum(n32 * e32, axis=1)[:, None]
            lobe /= length
            np.clip(lobe, 1e-30, 1.0, out=lobe)       # n.h (L = -E: N, section 7; n.h = 1 there, N.L <= 0 zeroes it)
            np.log(lobe, out=lobe)
            lobe *= np.float32(s)
            np.exp(lobe, out=lobe)
            lobe *= k
            lobe *= np.maximum(nl, 0.0) / np.maximum(nl, ne)
            m = length                                # m = 1 - L.h, then m^5
            m *= -0.5
            m += 1.0
            np.clip(m, 0.0, 1.0, out=m)
            m5 = m * m
            m5 *= m5
            m5 *= m
            fres = lobe * m5
            B[sub] = fres @ f
            A[sub] = lobe @ f - B[sub]
    return A, B


def ggx(radiance: np.ndarray, normals: np.ndarray, eyes: np.ndarray, roughness: float,
        chunk: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """(A, B), each (n, 3): the GGX specular integral of the environment at each (N, E) is F0 A + B with Schlick's
    Fresnel, for D the Trowbridge-Reitz distribution (Walter et al. 2007 Eq 33, alpha = max(roughness^2, 1e-3)) and
    the height-correlated Smith G2 over 4 N.L N.E (Heitz 2014 Eq 99): sum_t L_t D V N.L ((1 - m^5), m^5) Omega_t,
    m = 1 - L.h. No culling (GGX's tails fall as angle^-4); each point summed at the downsampling of the Blinn-Phong
    power of its width, s = 2/alpha^2 - 2 (Walter et al. 2007 sec. 5.2), and its N.E. N.E clamped to >= 1e-4."""
    a = max(float(roughness) ** 2, 1e-3)
    s = max(2.0 / (a * a) - 2.0, 1e-6)
    N = np.asarray(normals, np.float64)
    E = np.asarray(eyes, np.float64)
    return _by_downsampling(radiance, N, E, s, lambda small, sel, k: _ggx_at(small, N[sel], E[sel], a, chunk, k))


def ggx_near_angle(a: float) -> float:
    """The half-vector angle from N beyond which D(h) < GGX_NEAR_RATIO D(N): D / D(N) = a^4 / (c^2 (a^2 - 1) + 1)^2,
    c = cos theta (Walter et al. 2007 Eq 33)."""
    q = a * a / math.sqrt(GGX_NEAR_RATIO)          # c^2 (a^2 - 1) + 1 at the ratio
    if a >= 1.0 or q >= 1.0:
        return math.pi
    c2 = (q - 1.0) / (a * a - 1.0)
    return math.acos(math.sqrt(min(max(c2, 0.0), 1.0)))


def _ggx_at(small: np.ndarray, N: np.ndarray, E: np.ndarray, a: float, chunk: int,
            k: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """`ggx` of the points (N, E) on one (downsampled) environment, chunk points at a time; with k > 1 the texels
    near the chunk's reflection vectors (within their spread + 2 ggx_near_angle) as k x k sub-cells."""
    a2 = np.float32(a * a)
    return _near_cells_at(small, N, E, ggx_near_angle(a), chunk, k, MAX_PAIRS,
                          lambda n, e, d32, d64, f: _ggx_points(n, e, a2, d32, d64, f))


def _near_cells_at(small: np.ndarray, N: np.ndarray, E: np.ndarray, near_angle: float, chunk: int, k: int,
                   pairs: int, points) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the points (N, E) on one (downsampled) environment, chunk points at a time; with k > 1 the texels
    within the chunk's reflection vectors' spread + 2 near_angle as k x k sub-cells. points(N, E, d32, d64,
    flux32) sums some points over texels or cells (directions as rows (3, m)); at most `pairs` points x cells."""
    dirs, flux = _texels(small)
    d32_all = np.ascontiguousarray(dirs.T, np.float32)
    d64_all = np.ascontiguousarray(dirs.T)
    flux32_all = flux.astype(np.float32)
    A = np.zeros((len(N), 3))
    B = np.zeros((len(N), 3))
    if k > 1:                  # chunks of nearby reflection vectors, their near cones kept small (_groups)
        R_all = 2.0 * np.sum(N * E, axis=1)[:, None] * N - E
        R_all /= np.maximum(np.linalg.norm(R_all, axis=1, keepdims=True), 1e-12)
        chunks = [g[i:i + max(1, chunk // 2)] for g in _groups(R_all, 2.0 * near_angle)
                  for i in range(0, len(g), max(1, chunk // 2))]
    else:
        chunks = [np.arange(i, min(i + chunk, len(N))) for i in range(0, len(N), chunk)]
    for idx in chunks:
        d32, d64, flux32 = d32_all, d64_all, flux32_all
        if k > 1:
            R = R_all[idx]
            mean = R.mean(axis=0)
            mean /= max(np.linalg.norm(mean), 1e-12)
            cone = float(np.arccos(np.clip(R @ mean, -1.0, 1.0)).max()) + 2.0 * near_angle
            near = (dirs @ mean > math.cos(cone)) if cone < math.pi else np.ones(len(dirs), bool)
            cd, cf = subcells(small, np.nonzero(near)[0], k)
            d64 = np.ascontiguousarray(np.concatenate([dirs[~near], cd]).T)
            d32 = d64.astype(np.float32)
            flux32 = np.concatenate([flux[~near], cf]).astype(np.float32)
        for sub in np.array_split(idx, max(1, math.ceil(len(idx) * d32.shape[1] / pairs))):
            A[sub], B[sub] = points(N[sub], E[sub], d32, d64, flux32)
    return A, B


def _ggx_points(N: np.ndarray, E: np.ndarray, a2, d32: np.ndarray, d64: np.ndarray,
                flux32: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the points (N, E) over the texels or cells (directions d32, d64 as rows (3, m), flux32)."""
    n32 = N.astype(np.float32)
    ne = np.maximum(np.sum(N * E, axis=1), 1e-4).astype(np.float32)[:, None]
    nl = _dots(n32, d32)
    el = E[:, 0:1] * d64[0][None, :] + E[:, 1:2] * d64[1][None, :] + E[:, 2:3] * d64[2][None, :]
    length = np.sqrt(np.maximum(2.0 + 2.0 * el, 1e-30)).astype(np.float32)   # |L + E|, float64 (L ~ -E)
    nh = np.clip((nl + ne) / length, 0.0, 1.0)
    d = (1.0 - nh * nh) + nh * nh * a2           # D = a^2 / (pi d^2), |n x h|^2 = 1 - (n.h)^2
    lobe = a2 / (np.float32(np.pi) * d * d)
    nlp = np.maximum(nl, 0.0)
    lobe *= np.float32(0.5) / (ne * np.sqrt(nlp * nlp * (1 - a2) + a2) + nlp * np.sqrt(ne * ne * (1 - a2) + a2))
    lobe *= nlp
    m = np.clip(1.0 - 0.5 * length, 0.0, 1.0)    # 1 - L.h, L.h = |L + E| / 2
    fres = lobe * m ** 5
    b = (fres @ flux32).astype(np.float64)
    return (lobe @ flux32).astype(np.float64) - b, b


def lobe(cfg, params: dict, radiance: np.ndarray, normals: np.ndarray, eyes: np.ndarray,
         chunk: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """(A, B), each (n, 3): the integral of the environment under the configuration's declared specular lobe
    (cfg's `specular` choice, its parameters from `params`, missing ones at their defaults) at each (N, E) is
    F0 A + B: sum_t L_t f N.L Omega_t with f N.L the lobe's `radiance` operation (module docstring). Each point at
    the downsampling of the Phong power the lobe's `env` operation reads (lookdev/reference/mc_techniques.py
    lobe_power) and its N.E, with sub-cells within lobe_near_angle of the peak; N.E <= 0 as the lobe's twin treats it
    (the renderer's policy, equations.md section 7)."""
    from ..registry.config import twin_call, uniform_scope
    from ..shading.model import uniforms
    from .mc_techniques import lobe_power

    cfg = cfg.canonical()
    N = np.asarray(normals, np.float64)
    E = np.asarray(eyes, np.float64)
    with uniform_scope(uniforms(cfg, params)):
        s = max(lobe_power(cfg, params), 1e-6)
        near = lobe_near_angle(cfg)
        f0 = np.array([1.0, 0.0, 0.0])          # channel 0: F0 = 1 (A + B); channel 1: F0 = 0 (B)

        def points(n, e, d32, d64, flux32):
            m = d64.shape[1]
            f = np.asarray(twin_call(cfg, "specular", "radiance", N=np.repeat(n, m, axis=0),
                                     L=np.tile(d64.T, (len(n), 1)), E=np.repeat(e, m, axis=0), f0=f0), np.float64)
            f = f.reshape(len(n), m, 3)
            b = f[..., 1] @ flux32.astype(np.float64)
            return f[..., 0] @ flux32.astype(np.float64) - b, b

        return _by_downsampling(radiance, N, E, s, lambda small, sel, k: _near_cells_at(
            small, N[sel], E[sel], near, chunk, k, LOBE_PAIRS, points))


def lobe_near_angle(cfg, params: dict | None = None, ratio: float = NEAR_RATIO) -> float:
    """The half-vector angle from N beyond which the declared lobe's half-vector pdf (its `pdf_h` operation) stays
    below `ratio` of its value at N, on a grid of 1/4096 of a right angle (one step past the last angle above);
    inside a uniform_scope of the lobe's parameters, or with `params`."""
    from ..registry.config import twin_call, uniform_scope
    from ..shading.model import uniforms

    with uniform_scope(uniforms(cfg.canonical(), params) if params is not None else {}):
        theta = np.linspace(0.0, 0.5 * math.pi, 4097)
        p = np.asarray(twin_call(cfg, "specular", "pdf_h", cos_h=np.cos(theta), sin2_h=np.sin(theta) ** 2),
                       np.float64).reshape(-1)
    above = np.nonzero(p >= ratio * p[0])[0]
    return float(theta[min(int(above.max()) + 1, len(theta) - 1)]) if p[0] > 0 else 0.5 * math.pi

"""Monte Carlo ground truth for image-based lighting: the real environment integrated with a configuration's full
direct-light BRDF, on the GPU, for a list of shading points (normal N, eye vector E).

    L_o(E) = integral over the sphere of L_env(w) f_r(w, E) (N.w) dw

`material_direct` is the project's own GLSL (shaders/material/material.glsl: Eq 1, the Oren-Nayar family
Eq 10-25, FON, EON, the layered assembly with Eq 2-5), so the reference uses exactly the BRDF the renderer uses
for a directional light; what it does *not* use is any IBL approximation (SH, Eq 26-29, AmbientBRDF,
prefiltering, Eq 6-9).

Estimator (unbiased):  c E(N) + mean over samples of [material_direct(N, L, E) - c (N.L)+] L_env(L) / p(L)
  * Control variate: c (N.L)+ L_env(w), c per point = the configuration's diffuse part at L = N (the numpy twin,
    `lookdev.shading.model.direct` in DEBUG_MODE diffuse), whose integral c E(N) is exact: E(N) is the
    clamped-cosine irradiance of the piecewise-constant environment, sum over texels of L_t max(N.V_t, 0) with
    V_t = integral of w over the texel (closed form per latlong cell). That is exact for every texel wholly
    above or below the horizon of N; the few the horizon cuts contribute an error below 1e-4 of E. For Lambert
    the residual vanishes (zero variance); for the Oren-Nayar family and the layered bottom it is the small
    departure from c (N.L).
  * One-sample multiple importance sampling with the balance heuristic (Veach 1997, section 9.2.4): L is drawn
    from the mixture p = sum_t c_t p_t of the environment's luminance (latlong CDF: a texel with probability
    proportional to luminance x exact solid angle, then uniform in solid angle inside it, so
    p_env(w) = Y(w) / sum(Y Omega)), the cosine lobe around N (always present: p > 0 wherever N.L > 0) and up
    to two normalised Blinn-Phong half-vector lobes (p_h = (s+1)/(2 pi) (n.h)^s, p_L = p_h / (4 E.h)) for the
    specular and the coat.
  * Bright texels (a sun; `bright_texels`) are taken out of the sampled environment and summed texel by texel,
    one direction uniform in each texel's solid angle per batch: the integral over texel t of [f - c (N.L)+] L_t
    is Omega_t times that sample's value. The sampled techniques see the environment without them.
  * Mixture weights from the material (`techniques_for`): the lobe's share is the largest where the program has a
    specular lobe, at the power the lobe declares for its prefiltered lookup (`lobe_power`: ggx_bp_power for GGX).
  * Randomised quasi-Monte Carlo: Roberts' 5-d Kronecker sequence in 32-bit fixed point, Cranley-Patterson
    rotated by the pcg4d hash (Jarzynski and Olano 2020) of (point, batch seed). Each batch is an independent
    unbiased estimate; two configurations integrated with the same seeds see the same sample directions
    (common random numbers: their difference has far less noise than either).

The environment is piecewise constant per texel (NEAREST lookup, float32, docs/conventions.md latlong mapping),
the radiance the renderer's SH projection also integrates exactly.

Noise: the standard error of each point is the spread of its batch means / sqrt(batches); the image noise level
is RMS(stderr) / RMS(mean) (`MCResult.noise_rms_rel`). `integrate_converged` adds batches until that level is
reached (or the sample budget is spent) and says which.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import moderngl
import numpy as np

from ..config import ShaderConfig, used_param_decls
from ..environment import LUMINANCE, Environment
from ..latlong import texel_solid_angles
from ..shaderlib import ProgramCache, material_spec, shared_cache
from ..uniforms import write_uniforms
from .mc_albedo import albedo_table

PACK_WIDTH = 512
# bright texels summed one by one (bright_texels), at most: by default 64, a sun's few texels (sunset 7, city 6)
# at a small cost per batch (the progressive reference render keeps short batches); `lookdev report` asks for 512,
# which also takes in the studio's area lights (studio, s = 16, 1024 samples: image noise 4.6% with 64, 3.1% with
# 256, 1.25% with 512; each texel costs one BRDF evaluation per point and batch, as one sample does)
SUN_TEXELS = 64
DIFFUSE_SUN_TEXELS = 64  # ... for a program without a specular lobe
SUN_CONTRAST = 100.0     # ... each at least this many times the mean luminance
SUN_FRACTION = 0.01      # ... and this fraction of the brightest
_UNIT0 = 8  # texture units below this belong to the renderer

MC_FRAG = "report/montecarlo.frag"  # under shaders/: includes, #line and hot reload like every program



@dataclass(frozen=True)
class Techniques:
    """Mixture weights of the sampling techniques (normalised on use) and the two Blinn-Phong lobe powers."""

    env: float = 0.5
    cosine: float = 0.5
    lobe: float = 0.0
    coat: float = 0.0
    lobe_s: float = 64.0
    coat_s: float = 1000.0
    lobe_alpha: float = 0.0   # > 0: lobe A samples the GGX distribution of this alpha (Walter et al. 2007 Eq 35)

    def weights(self) -> tuple[float, float, float, float]:
        w = np.array([self.env, self.cosine, self.lobe, self.coat], dtype=np.float64)
        if w[1] <= 0.0:
            raise ValueError("the cosine technique must have a positive weight (it keeps p > 0 where N.L > 0)")
        w = w / w.sum()
        return tuple(float(x) for x in w)

    def powers(self) -> tuple[float, ...]:
        """The Blinn-Phong powers of the sampled lobes (the albedo quadrature's panel edges follow their widths)."""
        return tuple(s for s, w in ((self.lobe_s, self.lobe), (self.coat_s, self.coat)) if w > 0.0) or (1.0,)

    def describe(self) -> str:
        e, c, a, b = self.weights()
        parts = [f"env luminance {e:.2f}", f"cosine {c:.2f}"]
        if a:
            parts.append(f"GGX alpha={self.lobe_alpha:.3g} {a:.2f}" if self.lobe_alpha > 0.0
                         else f"Blinn-Phong s={self.lobe_s:g} {a:.2f}")
        if b:
            parts.append(f"Blinn-Phong s={self.coat_s:g} {b:.2f}")
        return ", ".join(parts)


def lobe_power(cfg: ShaderConfig, params: dict) -> float:
    """The Blinn-Phong power of the configuration's specular lobe, as its prefiltered lookup asks for it: the
    second argument of `env_specular` in the lobe's declared `env` operation (lookdev/models.py SPECULAR: the
    shininess for Eq 1, ggx_bp_power(roughness) for GGX); the shininess for the layered bottom lobe."""
    if cfg.layered or not cfg.has_specular:
        return float(params.get("shininess", 64.0))
    from ..config import twin_call
    scope = {f"u_{k}": np.asarray(v, np.float64) for k, v in params.items()}
    scope["env_specular"] = lambda R, s: s
    return float(np.asarray(twin_call(cfg, "specular", "env", scope, R=None)))


# Mixture weights: the balance heuristic is the best one-sample MIS weighting (Veach 1997, section 9.2.4: the
# power heuristic helps only with several samples per technique), so what matters is the share of each technique.
# The diffuse part is mostly carried by the control variate (exact for Lambert), so the residual is the specular
# lobe's: most samples follow the lobe, environment luminance sampling catches bright regions the lobe misses, and
# the cosine lobe keeps p > 0 wherever N.L > 0. Measured on the shader ball (1024 samples, bright texels summed):
# lobe 0.3 -> 0.6 lowers the specular image noise by 0-15%; 0.8 or more raises it (up to 4x at lobe 0.9, where
# the bright regions outside the lobe starve).
MIX_WITH_LOBE = {"env": 0.3, "cosine": 0.1, "lobes": 0.6}
MIX_DIFFUSE = {"env": 0.5, "cosine": 0.5}


def techniques_for(cfg: ShaderConfig, params: dict) -> Techniques:
    """Mixture for a configuration: environment + cosine always; the specular lobe(s) where the program has them,
    at the lobe's own power (`lobe_power`), sharing MIX_WITH_LOBE["lobes"]."""
    lobe = cfg.has_specular and cfg.debug_view != "diffuse" and not (cfg.layered and cfg.layer_solo == "top")
    coat = cfg.layered and cfg.layer_solo != "bottom" and cfg.debug_view != "diffuse"
    if not (lobe or coat):
        return Techniques(env=MIX_DIFFUSE["env"], cosine=MIX_DIFFUSE["cosine"])
    share = MIX_WITH_LOBE["lobes"] / (int(lobe) + int(coat))
    return Techniques(env=MIX_WITH_LOBE["env"], cosine=MIX_WITH_LOBE["cosine"], lobe=share if lobe else 0.0,
                      coat=share if coat else 0.0, lobe_s=lobe_power(cfg, params),
                      coat_s=float(params.get("coat_shininess", 1000.0)),
                      lobe_alpha=_ggx_alpha(cfg, params))


# Candidate mixtures (environment, cosine, lobe) a pilot pass chooses from per point (`MonteCarlo.integrate`), where
# the albedo control variate is taken: the fixed mixture's share of the lobe is right for no lobe everywhere. Measured
# (benchmarks/bench_mc_noise.py, courtyard, 2048 samples): lobe 0.3 is best at s = 5 (noise 2.8% against 3.1% at
# 0.6), lobe 0.93 at s = 64 and 512 (1.6% and 0.85% against 1.9% and 1.1%); the best per point beats the best fixed.
CANDIDATES = ((0.3, 0.1, 0.6), (0.6, 0.1, 0.3), (0.1, 0.05, 0.85), (0.03, 0.02, 0.95))


def _describe_mixtures(weights: np.ndarray, techniques: Techniques) -> str:
    """The lobe and the share of the points each candidate mixture was chosen for."""
    lobe = (f"GGX alpha={techniques.lobe_alpha:.3g}" if techniques.lobe_alpha > 0.0
            else f"Blinn-Phong s={techniques.lobe_s:g}")
    cand = MonteCarlo.candidates(techniques)
    share = [float(np.mean(np.all(np.isclose(weights, c), axis=1))) for c in cand]
    mix = ", ".join(f"{c[0]:.2f}/{c[1]:.2f}/{c[2]:.2f} at {100 * f:.0f}%" for c, f in zip(cand, share))
    return f"env luminance/cosine/{lobe} per point from a pilot: {mix}"


def uses_albedo(cfg: ShaderConfig, techniques: Techniques) -> bool:
    """Whether the estimator takes the albedo control variate: where a specular lobe is sampled (the residual of
    the diffuse control variate is then mostly the lobe's) and the BRDF is a single layer, whose albedo quadrature
    (lookdev/report/mc_albedo.py) has its kinks (N.L = N.E, the horizon) on panel edges."""
    return (techniques.lobe > 0.0 or techniques.coat > 0.0) and not cfg.layered


def _ggx_alpha(cfg: ShaderConfig, params: dict) -> float:
    """The GGX alpha of a single-layer GGX lobe (the sampler of lobe A), 0 for the Blinn-Phong lobes."""
    if cfg.layered or not cfg.has_specular or cfg.canonical().specular != "ggx":
        return 0.0
    from ..shading.ggx import ggx_alpha
    from ..shading.params import BY_NAME

    return float(ggx_alpha(float(params.get("roughness", BY_NAME["roughness"].default))))


STRETCH = 2.0            # integrate_converged: a reference projected to converge may take this many times the cap


def _projected_batches(noise: float, target: float, batches: int) -> int:
    """Batches the noise level projects to need for `target` (noise ~ 1/sqrt(batches)); huge when target is 0."""
    if noise <= target:
        return batches
    if target <= 0.0 or not np.isfinite(noise):
        return 2 ** 40
    return int(np.ceil(batches * (noise / target) ** 2))


@dataclass
class MCResult:
    mean: np.ndarray        # (P, 3) float64
    batches: np.ndarray     # (B, P, 3) float64 batch estimates
    samples: int            # per point, in all
    seconds: float
    techniques: str
    projected_samples: int = 0   # integrate_converged: samples per point the target would take at this noise
    beta: np.ndarray | None = None   # the albedo control variate's coefficients (P, 3); zeros where unused
    weights: np.ndarray | None = None   # the mixture weights per point (P, 4)

    @property
    def stderr(self) -> np.ndarray:
        b = len(self.batches)
        return np.std(self.batches, axis=0, ddof=1) / np.sqrt(b) if b > 1 else np.full_like(self.mean, np.inf)

    @property
    def noise_rms_rel(self) -> float:
        """RMS of the per-point standard error over the RMS of the estimate (the image noise level)."""
        return float(np.sqrt(np.mean(self.stderr ** 2)) / max(np.sqrt(np.mean(self.mean ** 2)), 1e-30))


def difference_noise(a: MCResult, b: MCResult) -> float:
    """Standard error of a - b (same seeds: common random numbers), relative to RMS(b), by batch means."""
    d = a.batches - b.batches
    se = np.std(d, axis=0, ddof=1) / np.sqrt(len(d))
    return float(np.sqrt(np.mean(se ** 2)) / max(np.sqrt(np.mean(b.mean ** 2)), 1e-30))


def cell_vectors(h: int, w: int) -> np.ndarray:
    """V_t = integral of w dw over each latlong texel (docs/conventions.md mapping), (h, w, 3) float64:
    with theta in [t0, t1], phi in [p0, p1] and w = (sin t sin p, cos t, -sin t cos p), dw = sin t dt dp,
    V = (S (cos p0 - cos p1), (sin^2 t1 - sin^2 t0)/2 (p1 - p0), -S (sin p1 - sin p0)),
    S = (t1 - t0)/2 - (sin 2t1 - sin 2t0)/4."""
    t = np.pi * np.arange(h + 1) / h
    p = 2.0 * np.pi * (np.arange(w + 1) / w - 0.5)
    s2 = (t[1:] - t[:-1]) / 2.0 - (np.sin(2 * t[1:]) - np.sin(2 * t[:-1])) / 4.0
    sy = (np.sin(t[1:]) ** 2 - np.sin(t[:-1]) ** 2) / 2.0
    cp, sp = np.cos(p), np.sin(p)
    out = np.empty((h, w, 3))
    out[..., 0] = s2[:, None] * (cp[:-1] - cp[1:])[None, :]
    out[..., 1] = sy[:, None] * (p[1:] - p[:-1])[None, :]
    out[..., 2] = -s2[:, None] * (sp[1:] - sp[:-1])[None, :]
    return out


class _IrradianceBlocks:
    """E(N) = sum_t L_t max(N.V_t, 0) over every texel, by blocks of texels: a block wholly above the horizon of N
    adds N.M_B with M_B = sum_t V_t L_t^T (3x3), one wholly below adds nothing, and only the blocks the horizon
    crosses are summed texel by texel. A block is classified with a bounding cone (centre, half-angle from its
    boundary points, plus a margin), so the result is the texel sum itself, not an approximation of it."""

    def __init__(self, radiance: np.ndarray, block: int = 16):
        h, w, _ = radiance.shape
        vectors = cell_vectors(h, w)
        rows = [(a, min(a + block, h)) for a in range(0, h, block)]
        cols = [(a, min(a + block, w)) for a in range(0, w, block)]
        self.v, self.l, self.m, centres, radii = [], [], [], [], []
        for r0, r1 in rows:
            t = np.linspace(np.pi * r0 / h, np.pi * r1 / h, 9)
            for c0, c1 in cols:
                v = vectors[r0:r1, c0:c1].reshape(-1, 3)
                l = radiance[r0:r1, c0:c1].reshape(-1, 3).astype(np.float64)
                p = 2.0 * np.pi * (np.linspace(c0 / w, c1 / w, 9) - 0.5)
                tt, pp = np.meshgrid(t, p, indexing="ij")
                edge = np.stack([np.sin(tt) * np.sin(pp), np.cos(tt), -np.sin(tt) * np.cos(pp)], -1).reshape(-1, 3)
                centre = v.sum(axis=0)
                centre = centre / max(np.linalg.norm(centre), 1e-30)
                # boundary points sampled at 1/8 of the block side: the margin covers the arcs between them
                radius = np.arccos(np.clip(edge @ centre, -1.0, 1.0)).max() + 2.0 * np.pi / min(h, 2 * w) + 1e-3
                self.v.append(v.astype(np.float64))
                self.l.append(l)
                self.m.append(v.T @ l)
                centres.append(centre)
                radii.append(radius)
        self.centres = np.array(centres)
        self.sin_r = np.sin(np.minimum(np.array(radii), np.pi / 2))
        self.m_all = np.stack(self.m)                   # (B, 3, 3)

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        n = np.asarray(normals, np.float64)
        cos_c = n @ self.centres.T                      # (P, B)
        above = cos_c >= self.sin_r[None, :]
        cross = ~above & (cos_c > -self.sin_r[None, :])
        out = np.einsum("pb,pbc->pc", above.astype(np.float64), np.einsum("pi,bic->pbc", n, self.m_all))
        for b in np.flatnonzero(cross.any(axis=0)):
            idx = np.flatnonzero(cross[:, b])
            cos = n[idx] @ self.v[b].T
            out[idx] += np.maximum(cos, 0.0) @ self.l[b]
        return out


def bright_texels(lum: np.ndarray, omega: np.ndarray, most: int | None = None) -> np.ndarray:
    """The compact bright sources (a sun) the estimator sums texel by texel instead of sampling: the brightest
    texels, at most `most` (default SUN_TEXELS; 0: none), of luminance at least SUN_CONTRAST times the
    environment's mean and SUN_FRACTION of its maximum; (K, 2) int array of (row, column), brightest first.

    Why: a sun of a few texels holds a small share of the luminance (sunset: 7 texels, 2.3%), so luminance
    sampling seldom picks it, and a sharp specular lobe seldom reaches it; where the sun lies inside the lobe at
    grazing, both techniques are poor and the sample variance is that of a rare large value (sunset, s = 512: 23%
    image noise after 1024 samples, 94% of it in 80 pixels). Summed over its texels, the sun's term has only the
    variance of the BRDF across one texel."""
    if most is not None and (isinstance(most, bool) or not isinstance(most, (int, np.integer)) or most < 0):
        raise ValueError(f"the number of bright texels to sum must be a whole number >= 0, got {most!r}")
    mean = float((lum * omega).sum() / (4.0 * np.pi))
    flat = lum.ravel()
    order = np.argsort(flat)[::-1][:SUN_TEXELS if most is None else most]
    keep = order[(flat[order] >= SUN_CONTRAST * mean) & (flat[order] >= SUN_FRACTION * flat.max())]
    return np.stack(np.unravel_index(keep, lum.shape), axis=1) if len(keep) else np.zeros((0, 2), int)


class EnvironmentSampler:
    """GPU textures of one environment for `MonteCarlo`: the bright texels (`bright_texels`), the radiance without
    them, its luminance pdf and the two CDFs; and the clamped-cosine irradiance E(N) of the control variate (of the
    whole environment)."""

    def __init__(self, ctx, env: Environment, bright: int | None = None, blocks: "_IrradianceBlocks | None" = None):
        full = np.asarray(env.radiance, dtype=np.float64)
        h, w, _ = full.shape
        omega = texel_solid_angles(h, w)[:, None]          # (h, 1), exact (docs/conventions.md)
        bright = bright_texels(np.maximum(full @ LUMINANCE, 0.0), omega, bright)
        rad = full.copy()
        rad[bright[:, 0], bright[:, 1]] = 0.0
        self.bright = bright
        lum = np.maximum(rad @ LUMINANCE, 0.0)
        weight = lum * omega
        total = weight.sum()
        if total <= 0.0 and not len(bright):
            raise ValueError(f"environment {env.name} has no light to sample")
        if total <= 0.0:            # nothing but the bright texels: sample the rest uniformly (it adds 0)
            weight = np.broadcast_to(omega, lum.shape).copy()
            total = weight.sum()
            lum = np.zeros_like(lum)
        rows = weight.sum(axis=1)
        marginal = np.concatenate([[0.0], np.cumsum(rows) / total])
        marginal[-1] = 1.0
        cond = np.zeros((h, w + 1))
        cum = np.cumsum(weight, axis=1)
        nz = rows > 0
        cond[nz, 1:] = cum[nz] / rows[nz, None]
        cond[~nz, 1:] = np.arange(1, w + 1) / w
        cond[:, -1] = 1.0
        self.pdf = weight / omega / total                    # per unit solid angle
        self.size = (w, h)
        self.name = env.name
        self._blocks = blocks if blocks is not None else _IrradianceBlocks(full)
        count = max(len(bright), 1)
        sun = np.zeros((2, count, 3))
        if len(bright):
            sun[0, :, 0], sun[0, :, 1] = bright[:, 1], bright[:, 0]          # (column i, row j)
            sun[0, :, 2] = omega[bright[:, 0], 0]
            sun[1] = full[bright[:, 0], bright[:, 1]]

        def tex(data, comps):
            data = np.ascontiguousarray(data, np.float32)
            t = ctx.texture((data.shape[1], data.shape[0]), comps, data.tobytes(), dtype="f4")
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            return t

        self.textures = {
            "t_mc_env": tex(rad, 3),
            "t_mc_env_pdf": tex(self.pdf, 1),
            "t_mc_marginal": tex(marginal[None, :], 1),
            "t_mc_conditional": tex(cond, 1),
            "t_mc_sun": tex(sun, 3),
        }

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        """E(N) = sum over texels of L_t max(N.V_t, 0) (module docstring), (P, 3) float64."""
        return self._blocks.irradiance(normals)

    def release(self) -> None:
        for t in self.textures.values():
            t.release()


def control_coefficient(cfg: ShaderConfig, params: dict, normals: np.ndarray, eyes: np.ndarray) -> np.ndarray:
    """c per point: the configuration's diffuse part at L = N, f_r(N, N, E) (N.L = 1), from the numpy twin;
    0 where the configuration shows only its specular."""
    from ..shading.model import direct

    if cfg.debug_view == "specular" or (cfg.layered and cfg.layer_solo == "top"):
        return np.zeros((len(normals), 3))
    p = {k: np.asarray(v, np.float64) for k, v in params.items()}
    diffuse_cfg = replace(cfg, debug_view="diffuse", has_env=False, light_count=1)
    return np.asarray(direct(diffuse_cfg, p, normals, normals, eyes), np.float64)


class MonteCarlo:
    """GPU Monte Carlo integrator of one environment (module docstring)."""

    def __init__(self, ctx, env: Environment, programs: ProgramCache | None = None, bright: int | None = None):
        self.ctx = ctx
        self.env = env
        # bright: the most texels summed where the program has a specular lobe (default SUN_TEXELS); a diffuse-only
        # program sums at most DIFFUSE_SUN_TEXELS (its residual after the control variate is small)
        self.sampler = EnvironmentSampler(ctx, env, bright)
        most = SUN_TEXELS if bright is None else bright
        self._diffuse_sampler = self.sampler if most <= DIFFUSE_SUN_TEXELS else None
        self._diffuse_most = min(most, DIFFUSE_SUN_TEXELS)
        self.programs = programs if programs is not None else shared_cache(ctx)
        self._irradiance: tuple[int, np.ndarray, np.ndarray] | None = None

    def sampler_for(self, techniques: Techniques) -> EnvironmentSampler:
        """The lobe sampler (more bright texels summed) where a specular lobe is sampled, else the diffuse one."""
        if techniques.lobe > 0.0 or techniques.coat > 0.0:
            return self.sampler
        if self._diffuse_sampler is None:
            self._diffuse_sampler = EnvironmentSampler(self.ctx, self.env, self._diffuse_most, self.sampler._blocks)
        return self._diffuse_sampler

    def program(self, cfg: ShaderConfig):
        cfg = replace(cfg, has_env=False, light_count=1)
        return self.programs.get(material_spec(MC_FRAG, cfg)), cfg

    def irradiance(self, normals: np.ndarray) -> np.ndarray:
        """E(N) of the control variate, cached for the last point set."""
        if self._irradiance is None or self._irradiance[1] is not normals:
            self._irradiance = (id(normals), normals, self.sampler.irradiance(normals))
        return self._irradiance[2]

    def integrate(self, cfg: ShaderConfig, params: dict, normals: np.ndarray, eyes: np.ndarray,
                  techniques: Techniques | None = None, batches: int = 16, per_batch: int = 256,
                  seed: int = 1, progress=None, control_variate: bool = True,
                  beta: np.ndarray | None = None, weights: np.ndarray | None = None) -> MCResult:
        """Batch estimates at each point. normals, eyes: (P, 3) world-space unit vectors. `control_variate`
        False: c = 0 and beta = 0, the plain MIS estimator (unbiased, noisier), which skips the exact irradiance
        E(N) of the control variate (a CPU sum over texels, about a millisecond per point) and the albedo table.
        beta: the albedo control variate's coefficients (P, 3) (`result.beta` of an earlier call, so that every
        batch of a reference is drawn alike); None: from a pilot pass where `uses_albedo` says so, else 0.
        weights: the mixture weights per point (P, 4) (`result.weights`); None: where `uses_albedo` says so, the
        candidate (CANDIDATES) a second pilot pass finds of least variance at each point, else the techniques'."""
        t0 = time.perf_counter()
        program, cfg = self.program(cfg)
        techniques = techniques or techniques_for(cfg, params)
        sampler = self.sampler_for(techniques)
        decls = used_param_decls(cfg)
        write_uniforms(program, decls, params)
        for name, value in (("u_mc_lobe_s", (techniques.lobe_s, techniques.coat_s)),
                            ("u_mc_lobe_alpha", techniques.lobe_alpha)):
            if name in program:
                program[name].value = value
        n = len(normals)
        if control_variate:
            control = control_coefficient(cfg, params, normals, eyes)
            constant = control * self.irradiance(normals)
        else:
            control, constant = np.zeros((n, 3)), 0.0
        albedo = None
        if control_variate and uses_albedo(cfg, techniques):
            mu = np.clip(np.sum(normals * eyes, axis=1), 0.0, 1.0)
            # the integral of m(L) = material_direct - c (N.L)+ over the hemisphere: a(N.E) - c pi
            albedo = albedo_table(cfg, params, float(mu.min()), techniques.powers())(mu) - np.pi * control
        default = np.broadcast_to(np.array(techniques.weights()), (n, 4))
        if albedo is None:
            beta, weights = np.zeros((n, 3)), default
        else:
            args = (program, sampler, normals, eyes, control)
            if beta is None:
                beta = self._pilot(*args, default, np.zeros((n, 3)), per_batch, seed, 1)
            if weights is None:
                moments = self._pilot(*args, default, beta, per_batch, seed, 2)
                weights = self.candidates(techniques)[np.argmin(moments, axis=1)]
            constant = constant + beta * albedo
        out = [data[:, :3] + constant for data in
               self._passes(program, sampler, techniques, normals, eyes, control, beta, weights, batches, per_batch,
                            seed, progress)]
        stack = np.stack(out)
        bright = len(sampler.bright)
        text = techniques.describe() if albedo is None else _describe_mixtures(weights, techniques)
        return MCResult(stack.mean(axis=0), stack, batches * per_batch, time.perf_counter() - t0,
                        text + (f"; {bright} bright texels summed" if bright else "")
                        + ("; albedo control variate" if albedo is not None else ""), beta=beta, weights=weights)

    @staticmethod
    def candidates(techniques: Techniques) -> np.ndarray:
        """The four candidate mixtures (CANDIDATES; the lobe share to lobe A), normalised, (4, 4)."""
        c = np.array([(e, k, lobe, 0.0) for e, k, lobe in CANDIDATES], np.float64)
        return c / c.sum(axis=1, keepdims=True)

    def _pilot(self, program, sampler, normals, eyes, control, weights, beta, per_batch, seed, mode) -> np.ndarray:
        """A pilot pass of per_batch samples with a seed of its own, so that what it chooses is independent of
        the estimate's samples and the estimate stays unbiased (shaders/report/montecarlo.frag).
        mode 1: beta per point and channel, sum w L_env / sum w with w = (Y(m) / p)^2: the constant that fits
        L_env best where the albedo variate's samples weigh most (it minimises the second moment of
        m (L_env - beta) / p over the pilot's samples). mode 2: (P, 4) the second moment of the estimate under each
        candidate mixture, estimated from the pilot's own samples (importance reweighting: g^2 / (p_k p))."""
        cand = self.candidates(Techniques())
        if "u_mc_candidates" in program:
            program["u_mc_candidates"].write(np.ascontiguousarray(cand, np.float32).tobytes())  # a column each
        data = self._passes(program, sampler, None, normals, eyes, control, beta, weights, 1, per_batch,
                            seed ^ (0x5BD1E995 * mode & 0xFFFFFFFF), None, pilot=mode)[0]
        if mode == 2:
            return np.where(np.isfinite(data), data, np.inf)
        weight = data[:, 3:4]
        return np.where(weight > 0.0, data[:, :3] / np.where(weight > 0.0, weight, 1.0), 0.0)

    def _passes(self, program, sampler, techniques, normals, eyes, control, beta, weights, batches, per_batch,
                seed, progress, pilot: int = 0) -> list[np.ndarray]:
        """`batches` draws of the fragment program over the packed points: (P, 4) float64 each."""
        n = len(normals)
        width = min(PACK_WIDTH, n)
        rows = -(-n // width)

        def pack(a):
            a = np.asarray(a)
            out = np.zeros((rows * width, a.shape[1]), np.float32)
            out[:n] = a
            return out.reshape(rows, width, a.shape[1])

        ctx = self.ctx
        inputs = [ctx.texture((width, rows), np.shape(a)[1], pack(a).tobytes(), dtype="f4")
                  for a in (normals, eyes, control, beta, weights)]
        target = ctx.texture((width, rows), 4, dtype="f4")
        fbo = ctx.framebuffer(color_attachments=[target])
        vao = ctx.vertex_array(program, [])
        out = []
        try:
            units = {"t_mc_normal": inputs[0], "t_mc_eye": inputs[1], "t_mc_control": inputs[2],
                     "t_mc_beta": inputs[3], "t_mc_weights": inputs[4], **sampler.textures}
            for unit, (name, tex) in enumerate(units.items(), start=_UNIT0):
                tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
                tex.use(unit)
                if name in program:
                    program[name].value = unit
            for name, value in (("u_mc_count", n), ("u_mc_width", width), ("u_mc_samples", per_batch),
                                ("u_mc_sun_count", len(sampler.bright)), ("u_mc_pilot", int(pilot))):
                if name in program:
                    program[name].value = value
            fbo.use()
            ctx.viewport = (0, 0, width, rows)
            ctx.scissor = None
            # no state another pass left on a shared context may reach the full-screen triangle
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
            for b in range(batches):
                program["u_mc_seed"].value = (seed * 7919 + b * 104729) & 0xFFFFFFFF
                vao.render(moderngl.TRIANGLES, vertices=3)
                data = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32)
                out.append(data.reshape(-1, 4)[:n].astype(np.float64))
                if progress is not None:
                    progress()
        finally:
            vao.release()
            fbo.release()
            target.release()
            for t in inputs:
                t.release()
        return out

    def integrate_converged(self, cfg, params, normals, eyes, target_noise: float, per_batch: int,
                            min_batches: int, max_batches: int, techniques: Techniques | None = None,
                            seed: int = 1, stretch: float = STRETCH) -> tuple[MCResult, bool]:
        """Add batches of `per_batch` samples until noise_rms_rel <= target_noise (True) or the cap (False). The
        cap is max_batches, stretched to `stretch` x max_batches while the batches the noise projects to need
        (B (noise / target)^2, the noise falling as 1/sqrt(B)) fit in it: a reference about to converge gets
        there, one that cannot stops at max_batches. `result.projected_samples` is that projection."""
        result = self.integrate(cfg, params, normals, eyes, techniques, min_batches, per_batch, seed)
        stack = result.batches
        spent = result.seconds
        longest = max(int(stretch * max_batches), max_batches)
        needed = _projected_batches(result.noise_rms_rel, target_noise, len(stack))
        while result.noise_rms_rel > target_noise:
            cap = longest if needed <= longest else max_batches
            if len(stack) >= cap:
                break
            more = min(max(len(stack) // 2, 2), cap - len(stack), max(needed - len(stack), 1))
            extra = self.integrate(cfg, params, normals, eyes, techniques, more, per_batch, seed + 1000 + len(stack),
                                   beta=result.beta, weights=result.weights)
            stack = np.concatenate([stack, extra.batches])
            spent += extra.seconds
            result = MCResult(stack.mean(axis=0), stack, len(stack) * per_batch, spent, result.techniques,
                              beta=result.beta, weights=result.weights)
            needed = _projected_batches(result.noise_rms_rel, target_noise, len(stack))
        result.projected_samples = int(min(needed, 2 ** 40)) * per_batch
        return result, result.noise_rms_rel <= target_noise

    def release(self) -> None:
        """Release the sampler's textures (the programs belong to the cache)."""
        if self._diffuse_sampler is not None and self._diffuse_sampler is not self.sampler:
            self._diffuse_sampler.release()
        self.sampler.release()


# -- shading points of a rendered image -----------------------------------------------------------------------

def surface_points(renderer, scene, size: tuple[int, int]):
    """The shader ball's shading points as the renderer shades them: (mask (h, w), N (P, 3), E (P, 3)), top row
    first.

    Deferred renderer (`Renderer.gbuffer`): N and the position are read back from its float32 G-buffer after a
    frame, and E = normalize(camera - position), exactly as shaders/surface.frag computes them; a pixel belongs
    to the mesh where the G-buffer was written (alpha 1). Otherwise N is read back from the surface pass in
    DEBUG_NORMAL mode and E = -(camera ray through the pixel centre). N is then the surface pass's visible normal
    (bent towards E where N.E < 0.1), so the ground truth shades the normal the renderer shades."""
    from ..oracle import camera_rays
    from ..visible_normal import visible_normal

    cfg = replace(scene.shader_config(), debug_view="normal")
    renderer.render_hdr(scene, size, cfg)
    w, h = size
    if hasattr(renderer, "gbuffer"):
        _, _, fbo = renderer.gbuffer(size)

        def read(attachment):
            data = np.frombuffer(fbo.read(components=4, attachment=attachment, dtype="f4"), np.float32)
            return data.reshape(h, w, 4)[::-1].astype(np.float64)

        normal, position = read(0), read(1)
        mask = normal[..., 3] > 0.5
        normals = normal[mask][:, :3]
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        eyes = scene.camera.eye()[None, :] - position[mask][:, :3]
        eyes /= np.linalg.norm(eyes, axis=1, keepdims=True)
        # the normal the surface pass shades with (shaders/visible_normal.glsl: bent towards E where N.E < 0.1)
        return mask, visible_normal(normals, eyes), eyes
    img = renderer.read_hdr(size).astype(np.float64)
    n = 2.0 * img - 1.0
    length = np.linalg.norm(n, axis=-1)
    mask = np.abs(length - 1.0) < 1e-3
    _, dirs = camera_rays(scene.camera, size)
    normals = n[mask] / length[mask][:, None]
    return mask, visible_normal(normals, -dirs[mask]), -dirs[mask]

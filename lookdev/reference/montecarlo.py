"""Monte Carlo ground truth for image-based lighting: the real environment integrated with a configuration's full
direct-light BRDF, on the GPU, for a list of shading points (normal N, eye vector E).

    L_o(E) = integral over the sphere of L_env(w) f_r(w, E) (N.w) dw

`material_direct` is the project's own GLSL (shaders/material/material.glsl: Eq 1, the Oren-Nayar family
Eq 10-25, FON, EON, the layered assembly with Eq 2-5), so the reference uses exactly the BRDF the renderer uses
for a directional light; what it does *not* use is any IBL approximation (SH, Eq 26-29, AmbientBRDF,
prefiltering, Eq 6-9).

Estimator (unbiased), with m(L) = material_direct(N, L, E) - c (N.L)+:

    c E(N) + beta a_m(E) + mean over samples of m(L) [L_env(L) - beta] / p(L)
  * Control variate: c (N.L)+ L_env(w), c per point = the configuration's diffuse part at L = N (the numpy twin,
    `lookdev.shading.model.direct` in DEBUG_MODE diffuse), whose integral c E(N) is exact: E(N) is the
    clamped-cosine irradiance of the piecewise-constant environment, sum over texels of L_t max(N.V_t, 0) with
    V_t = integral of w over the texel (closed form per latlong cell). That is exact for every texel wholly
    above or below the horizon of N; the few the horizon cuts contribute an error below 1e-4 of E. For Lambert
    the residual vanishes (zero variance); for the Oren-Nayar family and the layered bottom it is the small
    departure from c (N.L).
  * Albedo control variate (where `uses_albedo`: a single-layer program whose specular lobe is sampled): beta m(L)
    with beta per point and channel, whose integral beta a_m(E) is exact: a_m = a(N.E) - c pi, a the directional
    albedo of material_direct (lookdev/reference/mc_albedo.py: a deterministic quadrature to about 1e-6, tabulated
    over N.E). What it removes is the variance of m / p itself (the lobe's mismatch with its sampler, the samples
    lost below the horizon at grazing, the other techniques' samples far from the lobe), leaving that of
    L_env - beta. beta comes from a pilot pass with seeds of its own (`MonteCarlo._pilot`), so it is independent
    of the estimate's samples: the least-squares constant sum w L_env / sum w, w = (Y(m) / p)^2.
    Measured (benchmarks/bench_mc_noise.py, courtyard, 2048 samples, with the per-point mixture below): noise
    3.2% -> 3.0% at s = 5, 2.8% -> 2.4% at s = 16, 2.1% -> 1.6% at s = 64, 1.3% -> 0.84% at s = 512.
  * Multi-sample importance sampling with the balance heuristic (Veach 1997, section 9.2): technique t draws a
    fixed n_t = c_t N of the N samples and every sample is weighed by f / sum_t n_t p_t, i.e. f / (N p) with the
    mixture p = sum_t c_t p_t (c_t = n_t / N) of the environment's luminance (latlong CDF: a texel with probability
    proportional to luminance x exact solid angle, then uniform in solid angle inside it, so
    p_env(w) = Y(w) / sum(Y Omega)), the cosine lobe around N (always present: p > 0 wherever N.L > 0) and up
    to two normalised Blinn-Phong half-vector lobes (p_h = (s+1)/(2 pi) (n.h)^s, p_L = p_h / (4 E.h)) for the
    specular and the coat.
  * Bright texels (a sun; `bright_texels`) are taken out of the sampled environment and summed texel by texel,
    one direction uniform in each texel's solid angle per batch: the integral over texel t of [f - c (N.L)+] L_t
    is Omega_t times that sample's value. The sampled techniques see the environment without them.
  * Mixture weights from the material (`techniques_for`): the lobe's share is the largest where the program has a
    specular lobe, at the power the lobe declares for its prefiltered lookup (`lobe_power`: ggx_bp_power for GGX).
    Where the albedo variate is taken, the weights are chosen per point among four candidates (CANDIDATES): a
    second pilot pass estimates each candidate's second moment from its own samples (g^2 / (p_k p) for a sample
    g drawn from p) and the least wins; the estimate's samples never see the choice, so it stays unbiased.
  * Randomised quasi-Monte Carlo per technique: its j-th sample is the j-th point of a Kronecker sequence
    (Roberts' R_2 for the cosine and lobe techniques, four dimensions of R_5 for the environment's texel and the
    point inside it) in 32-bit fixed point, Cranley-Patterson rotated by the pcg4d hash (Jarzynski and Olano 2020)
    of (point, batch seed, technique). Each technique's samples stay stratified, which a one-sample mixture (one
    Kronecker dimension choosing the technique) broke: measured (benchmarks/bench_mc_noise.py, courtyard, 2048
    samples, albedo variate on) noise 3.0% -> 2.2% at s = 5, 2.4% -> 1.7% at s = 16, 1.6% -> 1.0% at s = 64,
    0.84% -> 0.50% at s = 512, GGX r = 0.5 2.2% -> 1.4%. Each batch is an independent unbiased estimate; two
    configurations integrated with the same seeds (and `plan`) see the same sample directions (common random
    numbers: their difference has far less noise than either).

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

from ..registry.config import ShaderConfig, used_param_decls
from ..environment.image import Environment
from ..render.shaderlib import ProgramCache, material_spec, shared_cache
from ..render.uniforms import write_uniforms
from .mc_albedo import albedo_table
from .mc_environment import (
    DIFFUSE_SUN_TEXELS,
    SUN_CONTRAST,
    SUN_FRACTION,
    SUN_TEXELS,
    EnvironmentSampler,
    _IrradianceBlocks,
    bright_texels,
    cell_vectors,
)
from .mc_points import surface_points  # noqa: F401 (re-exported)
from .mc_techniques import (
    CANDIDATES,
    MIX_DIFFUSE,
    MIX_WITH_LOBE,
    Techniques,
    candidate_mixtures,
    describe_mixtures,
    lobe_power,
    techniques_for,
    uses_albedo,
)

PACK_WIDTH = 512
_UNIT0 = 8  # texture units below this belong to the renderer

MC_FRAG = "reference/montecarlo.frag"  # under shaders/: includes, #line and hot reload like every program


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


def control_coefficient(cfg: ShaderConfig, params: dict, normals: np.ndarray, eyes: np.ndarray) -> np.ndarray:
    """c per point: the configuration's diffuse part at L = N, f_r(N, N, E) (N.L = 1), from the numpy twin;
    0 where the configuration shows only its specular."""
    from ..shading.model import direct

    if cfg.debug_view == "specular" or (cfg.layered and cfg.layer_solo == "top"):
        return np.zeros((len(normals), 3))
    p = {k: np.asarray(v, np.float64) for k, v in params.items()}
    diffuse_cfg = replace(cfg, debug_view="diffuse", has_env=False, light_count=1)
    return np.asarray(direct(diffuse_cfg, p, normals, normals, eyes), np.float64)


def _check_plan(beta, weights, n: int) -> None:
    """A given beta must be (P, 3) and finite; given weights (P, 4), finite, >= 0, summing to 1, with a positive
    cosine share (it keeps p > 0 wherever N.L > 0)."""
    if beta is not None:
        beta = np.asarray(beta)
        if beta.shape != (n, 3) or not np.all(np.isfinite(beta)):
            raise ValueError(f"beta must be a finite ({n}, 3) array, got shape {beta.shape}")
    if weights is not None:
        w = np.asarray(weights)
        if w.shape != (n, 4) or not np.all(np.isfinite(w)) or np.any(w < 0.0) \
                or not np.allclose(w.sum(axis=1), 1.0) or np.any(w[:, 1] <= 0.0):
            raise ValueError(f"mixture weights must be a ({n}, 4) array of shares >= 0 summing to 1 with a positive "
                             f"cosine share, got shape {w.shape}")


@dataclass
class Plan:
    """What the batches over one point set share (`MonteCarlo.prepare`)."""
    program: object
    sampler: object
    techniques: Techniques
    normals: np.ndarray
    eyes: np.ndarray
    control: np.ndarray
    constant: np.ndarray          # c E(N) (+ beta a_m(E)): the estimate's exact part, (P, 3)
    beta: np.ndarray | None
    weights: np.ndarray | None
    index0: int = 0
    text: str = ""
    albedo: bool = False          # the albedo control variate is taken (mixture weights chosen per point)


def describe_plan(weights: np.ndarray, plan: Plan) -> str:
    """The techniques text of a result: the mixtures over `weights` (of one plan, or of every tile's plan)."""
    bright = len(plan.sampler.bright)
    text = describe_mixtures(weights, plan.techniques) if plan.albedo else plan.techniques.describe()
    return text + (f"; {bright} bright texels summed" if bright else "") \
        + ("; albedo control variate" if plan.albedo else "")


class MonteCarlo:
    """GPU Monte Carlo integrator of one environment (module docstring)."""

    def __init__(self, ctx, env: Environment, programs: ProgramCache | None = None, bright: int | None = None):
        self.ctx = ctx
        self.env = env
        # bright: the most texels summed where the program has a specular lobe (default SUN_TEXELS); a diffuse-only
        # program sums at most DIFFUSE_SUN_TEXELS (its residual after the control variate is small)
        most = SUN_TEXELS if bright is None else bright
        self.sampler = EnvironmentSampler(ctx, env, most)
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
        plan = self.prepare(cfg, params, normals, eyes, techniques, per_batch, seed, control_variate, beta, weights)
        out = [data[:, :3] + plan.constant for data in self.run(plan, batches, per_batch, seed, progress)]
        stack = np.stack(out)
        return MCResult(stack.mean(axis=0), stack, batches * per_batch, time.perf_counter() - t0, plan.text,
                        beta=plan.beta, weights=plan.weights)

    def prepare(self, cfg: ShaderConfig, params: dict, normals: np.ndarray, eyes: np.ndarray,
                techniques: Techniques | None, per_batch: int, seed: int = 1, control_variate: bool = True,
                beta: np.ndarray | None = None, weights: np.ndarray | None = None, mu_lo: float | None = None,
                index0: int = 0, control: np.ndarray | None = None, irradiance: np.ndarray | None = None
                ) -> "Plan":
        """What the batches of `integrate` share (its docstring): the program, the control variates' coefficients
        and exact integrals, beta and the mixture weights (from the pilot passes where not given). mu_lo: the
        least N.E the albedo table must cover (default: these points'; a tile of a larger point set passes the
        whole set's, so that every tile reads one table). index0: these points' offset in the whole set (the
        samples' hash is seeded by the point's index in it, so a tile draws what the whole set draws there).
        control, irradiance: c and E(N) of these points where the caller has them (control_variate only)."""
        program, cfg = self.program(cfg)
        techniques = techniques or techniques_for(cfg, params)
        sampler = self.sampler_for(techniques)
        decls = used_param_decls(cfg)
        write_uniforms(program, decls, params)
        for name, value in (("u_mc_lobe_s", (techniques.lobe_s, techniques.coat_s)),
                            ("u_mc_lobe_declared", int(bool(techniques.lobe_declared)))):
            if name in program:
                program[name].value = value
        n = len(normals)
        if control_variate:
            if control is None:
                control = control_coefficient(cfg, params, normals, eyes)
            constant = control * (self.irradiance(normals) if irradiance is None else irradiance)
        else:
            control, constant = np.zeros((n, 3)), np.zeros((n, 3))
        albedo = None
        if control_variate and uses_albedo(cfg, techniques):
            mu = np.clip(np.sum(normals * eyes, axis=1), 0.0, 1.0)
            lo = float(mu.min()) if mu_lo is None else float(mu_lo)
            # the integral of m(L) = material_direct - c (N.L)+ over the hemisphere: a(N.E) - c pi
            albedo = albedo_table(cfg, params, lo, techniques.powers())(mu) - np.pi * control
        _check_plan(beta, weights, n)
        default = np.broadcast_to(np.array(techniques.weights()), (n, 4))
        plan = Plan(program, sampler, techniques, normals, eyes, control, constant, None, None, index0)
        if albedo is None:
            plan.beta, plan.weights = np.zeros((n, 3)), default
        else:
            plan.beta, plan.weights = (np.zeros((n, 3)) if beta is None else beta), default
            if beta is None:
                plan.beta = self._pilot(plan, per_batch, seed, 1)
            if weights is None:
                moments = self._pilot(plan, per_batch, seed, 2)
                plan.weights = candidate_mixtures()[np.argmin(moments, axis=1)]
            else:
                plan.weights = weights
            plan.constant = constant + plan.beta * albedo
        plan.albedo = albedo is not None
        plan.text = describe_plan(plan.weights, plan)
        return plan

    def run(self, plan: "Plan", batches: int, per_batch: int, seed: int, progress=None, consume=None):
        """`batches` draws of the plan's points: a list of (P, 4) float64 arrays, or, with consume(b, data),
        each handed over as it is read (nothing kept)."""
        return self._passes(plan.program, plan.sampler, plan.techniques, plan.normals, plan.eyes, plan.control,
                            plan.beta, plan.weights, batches, per_batch, seed, progress, index0=plan.index0,
                            consume=consume)

    def _pilot(self, plan: "Plan", per_batch: int, seed: int, mode: int) -> np.ndarray:
        """A pilot pass of per_batch samples with a seed of its own, so that what it chooses is independent of
        the estimate's samples and the estimate stays unbiased (shaders/reference/montecarlo.frag).
        mode 1: beta per point and channel, sum w L_env / sum w with w = (Y(m) / p)^2: the constant that fits
        L_env best where the albedo variate's samples weigh most (it minimises the second moment of
        m (L_env - beta) / p over the pilot's samples). mode 2: (P, 4) the second moment of the estimate under each
        candidate mixture, estimated from the pilot's own samples (importance reweighting: g^2 / (p_k p))."""
        cand = candidate_mixtures()
        program = plan.program
        if "u_mc_candidates" in program:
            program["u_mc_candidates"].write(np.ascontiguousarray(cand, np.float32).tobytes())  # a column each
        data = self._passes(program, plan.sampler, None, plan.normals, plan.eyes, plan.control, plan.beta,
                            plan.weights, 1, per_batch, seed ^ (0x5BD1E995 * mode & 0xFFFFFFFF), None, pilot=mode,
                            index0=plan.index0)[0]
        if mode == 2:
            return np.where(np.isfinite(data), data, np.inf)
        weight = data[:, 3:4]
        return np.where(weight > 0.0, data[:, :3] / np.where(weight > 0.0, weight, 1.0), 0.0)

    def _passes(self, program, sampler, techniques, normals, eyes, control, beta, weights, batches, per_batch,
                seed, progress, pilot: int = 0, index0: int = 0, consume=None) -> list[np.ndarray]:
        """`batches` draws of the fragment program over the packed points: (P, 4) float64 each (or each handed
        to consume(b, data), none kept)."""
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
            for name, value in (("u_mc_count", n), ("u_mc_index0", int(index0)), ("u_mc_width", width),
                                ("u_mc_samples", per_batch),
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
                data = data.reshape(-1, 4)[:n].astype(np.float64)
                if consume is None:
                    out.append(data)
                else:
                    consume(b, data)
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
                            seed: int = 1, stretch: float = STRETCH, plan: MCResult | None = None
                            ) -> tuple[MCResult, bool]:
        """Add batches of `per_batch` samples until noise_rms_rel <= target_noise (True) or the cap (False). The
        cap is max_batches, stretched to `stretch` x max_batches while the batches the noise projects to need
        (B (noise / target)^2, the noise falling as 1/sqrt(B)) fit in it: a reference about to converge gets
        there, one that cannot stops at max_batches. `result.projected_samples` is that projection.
        plan: an earlier result whose beta and mixture weights are taken instead of new pilot passes (common
        random numbers with it: the same seeds then draw the same directions)."""
        result = self.integrate(cfg, params, normals, eyes, techniques, min_batches, per_batch, seed,
                                beta=plan.beta if plan is not None else None,
                                weights=plan.weights if plan is not None else None)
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

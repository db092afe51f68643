"""The sampling techniques of the Monte Carlo ground truth (lookdev/reference/montecarlo.py) and their mixture
weights: environment luminance, the cosine lobe around N and up to two half-vector lobes: the single-layer lobe's own
sampler (its declared `sample_h` and `pdf_h` operations), Blinn-Phong at the powers the layered lobes declare; the
candidate mixtures a pilot pass chooses from per point; whether a configuration takes the albedo control variate."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..registry.config import ShaderConfig


@dataclass(frozen=True)
class Techniques:
    """Mixture weights of the sampling techniques (normalised on use), the two lobes' Blinn-Phong powers (the
    albedo quadrature's panels follow them) and the lobe A samples in their place, if declared."""

    env: float = 0.5
    cosine: float = 0.5
    lobe: float = 0.0
    coat: float = 0.0
    lobe_s: float = 64.0
    coat_s: float = 1000.0
    lobe_declared: str = ""   # the single-layer lobe whose declared sampler lobe A draws from ("": Blinn-Phong lobe_s)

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
            parts.append(f"{_lobe_text(self)} {a:.2f}")
        if b:
            parts.append(f"Blinn-Phong s={self.coat_s:g} {b:.2f}")
        return ", ".join(parts)


def lobe_power(cfg: ShaderConfig, params: dict) -> float:
    """The Blinn-Phong power of the configuration's specular lobe, as its prefiltered lookup asks for it: the
    second argument of `env_specular` in the lobe's declared `env` operation (lookdev/registry/models.py SPECULAR: the
    shininess for Eq 1, ggx_bp_power(roughness) for GGX); the shininess for the layered bottom lobe."""
    if cfg.layered or not cfg.has_specular:
        return float(params.get("shininess", 64.0))
    from ..registry.config import twin_call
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
                      lobe_declared=cfg.canonical().specular if lobe and not cfg.layered else "")


# Candidate mixtures (environment, cosine, lobe) a pilot pass chooses from per point (`MonteCarlo.integrate`), where
# the albedo control variate is taken: the fixed mixture's share of the lobe is right for no lobe everywhere.
# Measured (one-sample MIS with the albedo variate, courtyard, 2048 samples): lobe 0.3 is best at s = 5 (noise 2.8%
# against 3.1% at 0.6), lobe 0.93 at s = 64 and 512 (1.6% and 0.85% against 1.9% and 1.1%); the best per point
# beats the best fixed.
CANDIDATES = ((0.3, 0.1, 0.6), (0.6, 0.1, 0.3), (0.1, 0.05, 0.85), (0.03, 0.02, 0.95))


def candidate_mixtures() -> np.ndarray:
    """The four candidate mixtures (CANDIDATES) as normalised weights (environment, cosine, lobe A, lobe B), (4, 4)."""
    c = np.array([(e, k, lobe, 0.0) for e, k, lobe in CANDIDATES], np.float64)
    return c / c.sum(axis=1, keepdims=True)


def describe_mixtures(weights: np.ndarray, techniques: Techniques) -> str:
    """The lobe and the share of the points each candidate mixture was chosen for."""
    lobe = _lobe_text(techniques)
    cand = candidate_mixtures()
    share = [float(np.mean(np.all(np.isclose(weights, c), axis=1))) for c in cand]
    mix = ", ".join(f"{c[0]:.2f}/{c[1]:.2f}/{c[2]:.2f} at {100 * f:.0f}%" for c, f in zip(cand, share))
    return f"env luminance/cosine/{lobe} per point from a pilot: {mix}"


def uses_albedo(cfg: ShaderConfig, techniques: Techniques) -> bool:
    """Whether the estimator takes the albedo control variate: where a specular lobe is sampled (the residual of
    the diffuse control variate is then mostly the lobe's) and the BRDF is a single layer, whose albedo quadrature
    (lookdev/reference/mc_albedo.py) has its kinks (N.L = N.E, the horizon) on panel edges."""
    return (techniques.lobe > 0.0 or techniques.coat > 0.0) and not cfg.layered


def _lobe_text(techniques: Techniques) -> str:
    """Lobe A as the plan names it: the declared lobe's sampler (its family, and the Blinn-Phong power of its width
    that the albedo quadrature's panels follow) or the Blinn-Phong lobe at its power."""
    if techniques.lobe_declared:
        from ..registry.models import SPECULAR

        variant = SPECULAR.variant(techniques.lobe_declared)
        return f"{variant.family or variant.name} sampler (s={techniques.lobe_s:g})"
    return f"Blinn-Phong s={techniques.lobe_s:g}"

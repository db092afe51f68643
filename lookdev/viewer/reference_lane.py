"""The ground-truth lane: a lane whose mode is `reference` shows its configuration rendered by the report's GPU
Monte Carlo integrator (lookdev/reference/montecarlo.py), the way `lookdev render --reference` does
(lookdev/reference/render.py: the same shading points, environment frame, BRDF and background), accumulated
progressively while nothing changes.

* Restart: whenever the lane's render key changes (camera, a value, the configuration, the environment, the
  mesh, the size or scale) the lane forgets its sums and draws its real-time frame (the background, and a
  placeholder until the first pass reaches a pixel); the next frame that is not part of an interaction reads
  the shading points back (`surface_points`) and begins. While the user interacts (an orbit, a drag) it
  draws only the placeholder, labelled so: the real-time lanes keep their frame rate.
* Progress: each frame integrates one slice of the points (in a fixed random order, so a pass fills the image
  evenly) for one batch of `PER_BATCH` samples each; the slice is sized from the measured cost per point so the
  frame stays within the time budget it is given (lookdev/viewer/adaptive.py's frame budget less what the
  frame already spent). A *pass* is one batch at every point; the noise is estimated after every pass. The
  image follows the estimate at most every `SHOW_S` (and at the end of each pass).
* Estimator: the integrator's one-sample MIS (environment luminance, cosine, Blinn-Phong lobes) without its
  control variate, whose exact irradiance E(N) costs about a millisecond per point on the CPU (minutes for a
  full lane, at every restart): unbiased, noisier in the diffuse part than the headless path, same noise
  estimate. Each point keeps the running sum and sum of squares of its batch estimates (not the batches), so
  the estimate is, exactly as `MCResult.noise_rms_rel`: standard error = std(batches, ddof=1) / sqrt(B),
  noise = RMS(standard error) / RMS(estimate) over the mesh pixels.
* Stop: converged when the noise is at most the target (`ViewerState.reference_noise`) or `MAX_SPP` samples
  per pixel are spent; then the lane is not redrawn and the viewer sleeps on events.
* Bad input (`check_reference_scene`, `check_reference_mesh`: no environment, directional lights, texture maps,
  part materials, a debug view) sets the lane's error, which the overlay shows; the lane shows its real-time
  image meanwhile (never black, never NaN) and compares with no other lane.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import moderngl
import numpy as np

from ..errors import LookdevError
from ..reference.render import (
    MAX_SPP,
    check_reference_mesh,
    check_reference_scene,
    env_frame,
    integration_environment,
)

PER_BATCH = 16            # samples per point in one batch (a pass): small, so a pass takes few frames
MIN_PASSES = 2            # the least that estimates the noise
MIN_SLICE = 256           # points integrated in a frame at the least: progress even over budget
SNAPSHOT_S = 0.25         # the difference view's metrics and heat maps follow the lane at most this often
SHOW_S = 0.1              # the lane's image follows the estimate at most this often (and at each pass's end)


@dataclass
class RunningEstimate:
    """Per point: the number of batch estimates, their sum and sum of squares (float64)."""

    count: np.ndarray       # (P,) int
    total: np.ndarray       # (P, 3)
    squares: np.ndarray     # (P, 3)

    @classmethod
    def empty(cls, n: int) -> "RunningEstimate":
        return cls(np.zeros(n, np.int64), np.zeros((n, 3)), np.zeros((n, 3)))

    def add(self, index: np.ndarray, batches: np.ndarray) -> None:
        """Batch estimates (B, len(index), 3) of the points `index`."""
        self.count[index] += len(batches)
        self.total[index] += batches.sum(axis=0)
        self.squares[index] += (batches ** 2).sum(axis=0)

    @property
    def passes(self) -> int:
        """Batches every point has."""
        return int(self.count.min()) if len(self.count) else 0

    @property
    def mean(self) -> np.ndarray:
        return self.total / np.maximum(self.count, 1)[:, None]

    @property
    def stderr(self) -> np.ndarray:
        """std(batches, ddof=1) / sqrt(B) per point (`MCResult.stderr`); inf below two batches."""
        b = self.count[:, None].astype(np.float64)
        var = (self.squares - self.total ** 2 / np.maximum(b, 1.0)) / np.maximum(b - 1.0, 1.0)
        out = np.sqrt(np.maximum(var, 0.0) / np.maximum(b, 1.0))
        return np.where(b > 1, out, np.inf)

    @property
    def noise_rms_rel(self) -> float:
        """RMS(stderr) / RMS(mean) over the points (`MCResult.noise_rms_rel`)."""
        return float(np.sqrt(np.mean(self.stderr ** 2)) / max(np.sqrt(np.mean(self.mean ** 2)), 1e-30))


@dataclass
class _Points:
    """What one accumulation integrates: the shading points in the environment's frame and how they show."""

    cfg: object                 # the configuration as the integrator compiles it (no env, one light)
    params: dict
    normals: np.ndarray         # (P, 3)
    eyes: np.ndarray
    techniques: object
    order: np.ndarray           # the points in the order the slices take them
    pixels: np.ndarray          # (P,) flat index of each point in the image (top row first)
    hdr: np.ndarray             # (h, w, 3) float32: the real-time frame, the estimate replacing the mesh
    size: tuple[int, int]
    exposure: float
    tonemap: str
    intensity: float


class ReferenceLane:
    """The progressive Monte Carlo state of one reference lane (module docstring)."""

    def __init__(self, ctx, renderer):
        self.ctx, self.renderer = ctx, renderer
        self.key = None                        # render key of the accumulation
        self.placeholder_key = None            # render key of the real-time placeholder (a change, an interaction)
        self.error: str | None = None
        self.estimate: RunningEstimate | None = None
        self.noise: float | None = None        # after each pass
        self.converged = False
        self.target_noise = 0.0
        self.seconds = 0.0                     # spent integrating since the restart
        self.snapshot = 0                      # bumped when the metrics should follow the image
        self._snapshot_t = 0.0
        self._shown_t = 0.0
        self._mc = None
        self._mc_env = None
        self._points: _Points | None = None
        self._base = None                      # (key, HDR image) of the placeholder drawn for the next restart
        self._hdr_tex = None
        self._cursor = 0
        self._ms_per_point = None

    # -- what the label shows ---------------------------------------------------------------------------
    @property
    def samples(self) -> int:
        return 0 if self.estimate is None else self.estimate.passes * PER_BATCH

    def status(self) -> str:
        if self.error:
            return "reference: refused"
        if self.placeholder_key is not None and self.placeholder_key != self.key:
            return "reference: restarts when the view is still (real-time image)"
        if self.estimate is None:
            return "reference: starting"
        if self.estimate.passes == 0:
            return f"reference: first pass {100.0 * float(np.mean(self.estimate.count > 0)):.0f}%"
        noise = "-" if self.noise is None else f"{100.0 * self.noise:.2f}%"
        state = "converged" if self.converged else f"target {100.0 * self.target_noise:g}%"
        return f"reference: {self.samples} spp, noise {noise} ({state})"

    @property
    def comparable(self) -> bool:
        """Every point has an estimate (the difference view then compares against the ground truth)."""
        return self.error is None and self.estimate is not None and self.estimate.passes >= 1 \
            and self.placeholder_key in (None, self.key)

    # -- restart ----------------------------------------------------------------------------------------
    def placeholder(self, scene, cfg, size, target, key, keep: bool = False) -> None:
        """The first half of a restart: only the real-time frame, as a placeholder (while the user interacts,
        and in the frame a change arrives, so that frame costs what a real-time lane costs). `keep`: keep its
        HDR image as the background of the accumulation `restart` then begins."""
        self.key, self.placeholder_key = None, key          # the accumulation is gone
        self.estimate, self.noise, self.converged, self._points = None, None, False, None
        self._base = None
        if self._draw(scene, cfg, size, target) and keep:
            self._base = (key, self.renderer.read_hdr(size))

    def _draw(self, scene, cfg, size, target) -> bool:
        try:
            self.renderer.draw(scene, target.fbo, size, cfg)     # the background, and the image until a pass
            check_reference_scene(scene)
            check_reference_mesh(scene, self.renderer.mesh.mesh)
        except LookdevError as exc:       # refused, or a program that does not compile: the reason on the lane
            self.error = f"reference lane: {exc}"
            self.ctx.scissor = None
            return False
        self.error = None
        return True

    def restart(self, scene, cfg, size, target, key, target_noise: float) -> None:
        """A new accumulation for `scene` (the lane's scene at this size): draw its real-time frame into
        `target`, read back the shading points; on bad input set `error` (the real-time frame stays)."""
        from ..reference.montecarlo import MonteCarlo, surface_points, techniques_for

        self.key, self.placeholder_key, self.target_noise = key, None, float(target_noise)
        self.estimate, self.noise, self.converged, self.seconds = None, None, False, 0.0
        self._points, self._cursor = None, 0
        kept, self._base = self._base, None
        if kept is not None and kept[0] == key:
            base = kept[1]                  # the placeholder's frame (the last frame) is this scene's
        elif not self._draw(scene, cfg, size, target):
            return
        else:
            base = self.renderer.read_hdr(size)
        mask, normals, eyes = surface_points(self.renderer, scene, size)
        if not mask.any():
            self.error = "reference lane: the mesh covers no pixel of the lane: nothing to integrate"
            return
        env = self.renderer.env.env
        if self._mc is None or self._mc_env is not env:
            self.release_integrator()
            self._mc, self._mc_env = MonteCarlo(self.ctx, integration_environment(env), self.renderer.programs), env
        params = dict(scene.params.values)
        rotation = float(params.get("env_rotation", 0.0))
        normals, eyes = env_frame(normals, rotation), env_frame(eyes, rotation)
        mc_cfg = replace(cfg, has_env=False, light_count=1)
        self._points = _Points(mc_cfg, params, normals, eyes, techniques_for(mc_cfg, params),
                               np.random.default_rng(len(normals)).permutation(len(normals)),
                               np.flatnonzero(mask.ravel()), np.ascontiguousarray(base, np.float32), tuple(size),
                               float(scene.params["exposure"]), scene.tonemap,
                               float(params.get("env_intensity", 1.0)))
        self.estimate = RunningEstimate.empty(len(normals))

    # -- progress ---------------------------------------------------------------------------------------
    def advance(self, target, budget_ms: float) -> bool:
        """Integrate one slice within `budget_ms`, and show the estimate in `target` (at most every `SHOW_S`,
        and at the end of each pass); False when nothing was done (converged, refused, waiting)."""
        pts = self._points
        if pts is None or self.converged or self.error or self.placeholder_key not in (None, self.key):
            return False
        n = len(pts.order)
        want = MIN_SLICE * 4 if self._ms_per_point is None else int(budget_ms / max(self._ms_per_point, 1e-6))
        count = int(min(max(want, MIN_SLICE), n - self._cursor))
        index = pts.order[self._cursor:self._cursor + count]
        seed = 1 + 7 * self.estimate.passes + 100003 * (self._cursor // MIN_SLICE)   # distinct per (pass, slice)
        t0 = time.perf_counter()
        try:
            result = self._mc.integrate(pts.cfg, pts.params, pts.normals[index], pts.eyes[index], pts.techniques,
                                        1, PER_BATCH, seed, control_variate=False)
        except LookdevError as exc:           # the integrator's program does not compile (a shader edit)
            self.error = f"reference lane: {exc}"
            self.ctx.scissor = None
            return False
        ms = (time.perf_counter() - t0) * 1e3
        self.seconds += ms / 1e3
        per = ms / count
        self._ms_per_point = per if self._ms_per_point is None else 0.7 * self._ms_per_point + 0.3 * per
        if not np.isfinite(result.batches).all():
            self.error = ("reference lane: the integrator returned non-finite estimates (NaN/Inf) for this "
                          "material; accumulation stopped")
            return False
        self.estimate.add(index, result.batches)
        est = self.estimate
        pts.hdr.reshape(-1, 3)[pts.pixels[index]] = est.total[index] / est.count[index][:, None] * pts.intensity
        self._cursor += count
        finished = self._cursor >= n
        if finished:                            # a pass is complete: estimate the noise, maybe stop
            self._cursor = 0
            if self.estimate.passes >= MIN_PASSES:
                self.noise = self.estimate.noise_rms_rel
                self.converged = self.noise <= self.target_noise or self.samples >= MAX_SPP
        now = time.perf_counter()
        if finished or now - self._shown_t >= SHOW_S:
            self.show(target)
            self._shown_t = now
            if self.comparable and (self.converged or now - self._snapshot_t >= SNAPSHOT_S):
                self.snapshot += 1
                self._snapshot_t = now
        return True

    def image(self) -> np.ndarray:
        """The lane's linear HDR image (before exposure), (h, w, 3) float32 top row first: the real-time
        frame's background and, on the mesh, the estimate (the real-time pixels where a first pass has not
        reached yet)."""
        return self._points.hdr

    def show(self, target) -> None:
        """The estimate, exposed and tone mapped by the renderer's display pass (as every lane), into `target`."""
        pts = self._points
        if self._hdr_tex is None or self._hdr_tex.size != pts.size:
            if self._hdr_tex is not None:
                self._hdr_tex.release()
            self._hdr_tex = self.ctx.texture(pts.size, 3, dtype="f4")
            self._hdr_tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._hdr_tex.write(np.ascontiguousarray(pts.hdr[::-1]).tobytes())
        self.renderer.display(self._hdr_tex, target.fbo, pts.size, pts.exposure, pts.tonemap)

    def exposed(self) -> np.ndarray | None:
        """The image with the exposure applied (what a screenshot's EXR holds), or None before a restart."""
        if self._points is None or not self.comparable:
            return None
        return self._points.hdr * np.float32(2.0 ** self._points.exposure)

    def summary(self) -> dict:
        """For a screenshot's metadata."""
        return {"samples_per_pixel": self.samples, "noise_rms_rel": self.noise, "converged": self.converged,
                "target_noise": self.target_noise, "per_batch": PER_BATCH, "error": self.error,
                "estimator": "one-sample MIS without control variate; noise = RMS over mesh pixels of the "
                             "batch-means standard error / RMS of the estimate"}

    # -- resources --------------------------------------------------------------------------------------
    def release_integrator(self) -> None:
        if self._mc is not None:
            self._mc.release()
        self._mc = self._mc_env = None

    def release(self) -> None:
        self.release_integrator()
        if self._hdr_tex is not None:
            self._hdr_tex.release()
            self._hdr_tex = None


class ReferenceLanes(dict):
    """The compositor's reference lanes: lane index -> `ReferenceLane` (lookdev/viewer/lanes.py draws the
    real-time lanes first, then calls `update` for each reference lane with the time left)."""

    def __init__(self, ctx, renderer):
        super().__init__()
        self.ctx, self.renderer = ctx, renderer

    def keep_only(self, lanes) -> None:
        for lane in list(self):
            if lane not in lanes:
                self.pop(lane).release()

    def update(self, state, lane: int, scene, render_key: tuple, target, fresh: bool, budget_ms: float,
               interacting: bool) -> tuple[bool, tuple]:
        """Restart lane `lane` on any change (a placeholder frame first; the points are read back in the next
        frame that is not part of an interaction), else integrate a slice. Returns (drew or integrated, the key
        the heat maps and metrics follow)."""
        ref = self.get(lane)
        if ref is None:
            ref = self[lane] = ReferenceLane(self.ctx, self.renderer)
        key = render_key + (state.reference_noise, tuple(sorted(scene.maps)), scene.mesh_materials)
        cfg = state.lanes[lane].cfg
        changed = False
        if fresh or (ref.key != key and ref.placeholder_key != key):
            ref.placeholder(scene, cfg, scene_size(scene), target, key, keep=not interacting)
            changed = True
        elif ref.key != key and not interacting:
            ref.restart(scene, cfg, scene_size(scene), target, key, state.reference_noise)
            changed = True
            budget_ms = 0.0                 # the restart took this frame's share: one small slice
        changed = ref.advance(target, budget_ms) or changed
        state.lanes[lane].error = ref.error
        return changed, (key, ref.snapshot if ref.comparable else None)

    def comparable(self, state, lane: int) -> bool:
        """A real-time lane always; a reference lane once every pixel has an estimate and nothing refused it."""
        ref = self.get(lane)
        return state.lanes[lane].mode != "reference" or (ref is not None and ref.comparable)

    def captured(self, state, lane: int, size, target, shown) -> np.ndarray | None:
        """For a screenshot: a reference lane's image copied from `shown` (its lane target) into `target`, its
        exposed HDR returned; None for a real-time lane or a refused reference (drawn in real time, as the
        view shows it)."""
        if state.lanes[lane].mode != "reference":
            return None
        ref = self.get(lane)
        if ref is not None and ref.error:
            return None
        image = None if ref is None else ref.exposed()
        if image is None or shown is None or shown.size != tuple(size):
            raise LookdevError(f"lane {chr(65 + lane)} (reference) has no estimate at the screenshot's size "
                               "yet: take it when the view is still")
        self.ctx.copy_framebuffer(target.fbo, shown.fbo)
        return image

    def release(self) -> None:
        self.keep_only(())


def scene_size(scene) -> tuple[int, int]:
    return (int(scene.width), int(scene.height))

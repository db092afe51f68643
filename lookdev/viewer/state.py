"""Viewer state: the shared scene, the comparison lanes (each a configuration with its own parameter values),
parameter linking across lanes, layout, navigation and messages. No GL and no imgui here.

Lane 0's `params` *is* the scene's `ParamValues`: a slider on lane 0 writes into the scene. A linked parameter
is written into every lane at once; an unlinked one into its lane only. Structural choices are per lane and
build a new `ShaderConfig`; values never do.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

from ..registry.config import CONFIGS, USER_CHOICES, ShaderConfig, with_choices
from ..scene import supersample
from ..errors import LookdevError
from ..registry.named_config import NamedConfig
from ..registry.param import ParamValues
from ..reference.render import NOISE_RANGE
from ..scene.scene import Light, Scene

MAX_LANES = 4
LAYOUTS = ("grid", "wipe", "difference")
BACKGROUND_MODES = ("shown", "blurred", "hidden")
LIGHTING_LOCKS = ("world", "camera")
# how a lane renders: the real-time program, or its ground truth by progressive Monte Carlo
# (lookdev/viewer/reference_lane.py)
LANE_MODES = ("realtime", "reference")
# the reference lane's default noise target: its estimator has no control variate (reference_lane.py), so
# `--reference`'s 0.005 would take minutes on a software rasteriser; 0.02 takes seconds at a 320x180 lane
REFERENCE_NOISE = 0.02
BLUR_DEFAULT = 0.35
# structural choices a lane can change besides its named configuration
LANE_CHOICES = tuple(c.name for c in USER_CHOICES)
_LANE_DECLS = {c.name: c for c in USER_CHOICES}
# choices kept when a lane switches its named configuration (viewing aids, not the model)
_KEPT_ON_SWITCH = ("debug_view", "layer_solo")


def reference_noise_value(noise: Any) -> float:
    """The noise target of reference lanes (relative RMS noise, as `lookdev render --reference --noise`), or
    LookdevError naming the range."""
    lo, hi = NOISE_RANGE
    if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not (
            math.isfinite(noise) and lo <= noise <= hi):
        raise LookdevError(f"the reference noise target must be a number in [{lo:g}, {hi:g}] (relative RMS "
                           f"noise of the image), got {noise!r}")
    return float(noise)


def choice_value(name: str, value: Any) -> Any:
    """Validate one structural choice: the value in the type `ShaderConfig` holds, or LookdevError."""
    if name not in _LANE_DECLS:
        raise LookdevError(f"unknown structural choice '{name}'; known: {', '.join(LANE_CHOICES)}")
    return _LANE_DECLS[name].coerce(value)


@dataclass
class Lane:
    base: str                  # the named configuration (a CONFIGS key)
    cfg: ShaderConfig          # its structural choices, overrides included
    params: ParamValues
    error: str | None = None   # the latest draw error (a shader that does not compile), shown over the lane
    mode: str = "realtime"     # LANE_MODES

    @classmethod
    def from_config(cls, config: NamedConfig | str, params: ParamValues) -> "Lane":
        config = NamedConfig.parse(config)
        return cls(config.base, config.cfg, params)

    @property
    def config(self) -> NamedConfig:
        """The lane's configuration as the scene carries it (no text in between)."""
        return NamedConfig(self.base, self.cfg)

    @property
    def config_text(self) -> str:
        return self.config.text

    def label(self, index: int) -> str:
        kind = " (Monte Carlo reference)" if self.mode == "reference" else ""
        return f"{chr(ord('A') + index)}: {self.config_text}{kind}"

    def set_mode(self, mode: str) -> None:
        if mode not in LANE_MODES:
            raise LookdevError(f"a lane's mode must be one of {', '.join(LANE_MODES)}, got {mode!r}")
        self.mode = mode

    def switch_config(self, base: str) -> None:
        if base not in CONFIGS:
            raise LookdevError(f"unknown configuration '{base}'; known: {', '.join(CONFIGS)}")
        kept = {k: getattr(self.cfg, k) for k in _KEPT_ON_SWITCH}
        self.base, self.cfg = base, replace(CONFIGS[base][0], **kept)

    def set_choice(self, name: str, value: Any) -> None:
        self.cfg = with_choices(self.cfg, {name: choice_value(name, value)})   # with the value's companions


@dataclass
class Message:
    text: str
    level: str = "info"            # "info" or "error"
    at: float = field(default_factory=time.monotonic)


@dataclass
class ViewerState:
    scene: Scene                   # shared by every lane: mesh, environment, camera, lights, tone mapper, view
    lanes: list[Lane]
    linked: set[str]               # parameters every lane shares
    layout: str = "grid"
    wipe: float = 0.5              # wipe line, fraction of the view width from the left
    wipe_lanes: tuple[int, int] = (0, 1)
    reference: int = 0             # lane the difference view and the metrics compare against
    baseline: int = 0              # lane the timers' relative costs divide by
    diff_gain: float = 4.0         # heat map: |difference| * gain, 1 = white
    focus: int = 0                 # lane whose parameters the panel shows
    turntable: bool = False
    turntable_speed: float = 20.0  # degrees per second, camera yaw
    lighting: str = "world"        # lighting (environment and lights) locked to the world or the camera
    interactive_scale: float | None = None  # resolution of lane renders while interacting; None: adaptive
    reference_noise: float = REFERENCE_NOISE  # a reference lane stops at this relative noise (or MAX_SPP)
    # jittered samples a still view accumulates per lane (lookdev/scene/supersample.py); read at construction from the
    # module so a test session can start its viewers at one sample
    still_samples: int = field(default_factory=lambda: supersample.VIEWER_SAMPLES)
    messages: list[Message] = field(default_factory=list)

    @classmethod
    def from_scene(cls, scene: Scene) -> "ViewerState":
        lane = Lane.from_config(scene.config, scene.params)
        state = cls(scene=scene, lanes=[lane], linked=set(scene.params.decls))
        if scene.samples > 1:                   # a scene's own count (--samples, [view] samples) wins
            state.still_samples = scene.samples
        return state

    # -- messages ---------------------------------------------------------------------------------------
    def notify(self, text: str, level: str = "info") -> None:
        self.messages.append(Message(text, level))
        del self.messages[:-12]

    def errors(self) -> list[Message]:
        return [m for m in self.messages if m.level == "error"]

    # -- lanes ------------------------------------------------------------------------------------------
    def lane(self, index: int) -> Lane:
        if not 0 <= index < len(self.lanes):
            raise LookdevError(f"no lane {index}: there are {len(self.lanes)} (0-{len(self.lanes) - 1})")
        return self.lanes[index]

    def add_lane(self, config: NamedConfig | str | None = None, source: int | None = None) -> int:
        if len(self.lanes) >= MAX_LANES:
            raise LookdevError(f"at most {MAX_LANES} lanes")
        src = self.lane(self.focus if source is None else source)
        lane = Lane.from_config(config, src.params.copy()) if config else \
            Lane(src.base, src.cfg, src.params.copy())
        self.lanes.append(lane)
        if len(self.lanes) == 2:
            self.wipe_lanes = (0, 1)
        return len(self.lanes) - 1

    def remove_lane(self, index: int) -> None:
        self.lane(index)
        if len(self.lanes) == 1:
            raise LookdevError("the last lane cannot be removed")
        if index == 0:
            # lane 0 holds the scene's ParamValues: the next lane's values move into that object
            self.scene.params.values = dict(self.lanes[1].params.values)
            self.lanes[1].params = self.scene.params
        del self.lanes[index]
        n = len(self.lanes)

        def fix(i: int) -> int:
            if i == index:
                return max(0, index - 1)
            return i - 1 if i > index else i

        self.focus, self.reference, self.baseline = fix(self.focus), fix(self.reference), fix(self.baseline)
        a, b = fix(self.wipe_lanes[0]), fix(self.wipe_lanes[1])
        if a == b and n > 1:
            b = (a + 1) % n
        self.wipe_lanes = (a, b)

    def set_reference_noise(self, noise: float) -> None:
        self.reference_noise = reference_noise_value(noise)

    # -- values -----------------------------------------------------------------------------------------
    def set_param(self, index: int, name: str, value: Any) -> list[int]:
        """Validate through the declaration, write into the lane (every lane if linked); return lanes written."""
        lane = self.lane(index)
        value = lane.params.decl(name).validate(value)
        targets = range(len(self.lanes)) if name in self.linked else [index]
        for i in targets:
            self.lanes[i].params.values[name] = value
        return list(targets)

    def link(self, name: str, on: bool, source: int | None = None) -> None:
        """Link (copying the source lane's value into every lane) or unlink a parameter."""
        src = self.lane(self.focus if source is None else source)
        src.params.decl(name)
        if on:
            self.linked.add(name)
            for lane in self.lanes:
                lane.params.values[name] = src.params.values[name]
        else:
            self.linked.discard(name)

    def differing(self, name: str) -> bool:
        values = {repr(lane.params.values.get(name)) for lane in self.lanes}
        return len(values) > 1

    # -- what a lane draws ------------------------------------------------------------------------------
    def lane_scene(self, index: int, size: tuple[int, int] | None = None) -> Scene:
        """The scene lane `index` draws: shared scene, the lane's configuration and values, and the lighting
        rotated with the camera's orbit when it is locked to the camera (about the up axis: the environment
        rotates only about it)."""
        lane = self.lane(index)
        params = lane.params
        lights = self.scene.lights
        if self.lighting == "camera":
            yaw = self.scene.camera.yaw
            params = params.copy()
            params.values["env_rotation"] = _wrap_degrees(params.values["env_rotation"] + yaw)
            lights = [Light(tuple(rotate_y(l.direction, yaw)), l.weight) for l in lights]
        width, height = size or (self.scene.width, self.scene.height)
        camera = self.scene.camera
        aspect = width / max(height, 1)
        if aspect < 1.0:
            # a lane taller than wide (two side by side): keep the horizontal field of view of a square view
            # so the framed mesh still fits; the lane's scene carries this camera, headless renders it alike
            camera = copy.copy(camera)
            half = math.radians(camera.fov_y) / 2.0
            camera.fov_y = min(120.0, math.degrees(2.0 * math.atan(math.tan(half) / aspect)))
        return replace(self.scene, params=params, config=lane.config, lights=lights, camera=camera,
                       width=int(width), height=int(height))

    def snapshot_scene(self, index: int | None = None) -> Scene:
        """An independent copy of the focused (or given) lane's scene, world-locked values: for presets."""
        lane = self.lane(self.focus if index is None else index)
        return replace(self.scene, params=lane.params.copy(), config=lane.config,
                       camera=copy.copy(self.scene.camera), lights=list(self.scene.lights))

    # -- background -------------------------------------------------------------------------------------
    @property
    def background_mode(self) -> str:
        if not self.scene.background:
            return "hidden"
        return "blurred" if self.lanes[0].params["background_blur"] > 0 else "shown"

    def set_background_mode(self, mode: str) -> None:
        if mode not in BACKGROUND_MODES:
            raise LookdevError(f"background must be one of {', '.join(BACKGROUND_MODES)}, got {mode!r}")
        self.scene.background = mode != "hidden"
        if mode == "shown":
            self.set_param(0, "background_blur", 0.0)
        elif mode == "blurred" and self.lanes[0].params["background_blur"] == 0:
            self.set_param(0, "background_blur", BLUR_DEFAULT)


def rotate_y(v, degrees: float) -> tuple[float, float, float]:
    """Rotation about +Y by `degrees` (right-handed: +Z turns towards +X), the camera's yaw convention."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    x, y, z = (float(t) for t in v)
    return (c * x + s * z, y, -s * x + c * z)


def _wrap_degrees(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def shader_config_fields() -> list[str]:
    return [f.name for f in fields(ShaderConfig)]

"""The interactive viewer: a glfw window, the shared `Renderer`, the lanes, the imgui interface, the frame loop.

One frame: poll events and dropped files -> poll shaders/ for changes -> build the interface (its callbacks
call `ViewerActions`; a slider's value is in place before anything is drawn) -> navigation -> draw the lanes
whose render key changed (`Renderer.draw`, the headless call) -> blit the view to the window -> draw the
interface -> swap. A value changed by a slider therefore shows in the frame that handled the input.

While the user interacts (a slider, the camera, the wipe line, the turntable) lanes render at the scale the
governor picks from the measured frame cost (lookdev/viewer/adaptive.py; or a fixed `interactive_scale`), and
while the camera moves the geometry pass draws the mesh's decimated proxy (lookdev/mesh/lod.py); the frame after
the interaction ends redraws at full resolution with the full mesh. When nothing changed nothing is
redrawn, and `run()` sleeps on events (`step`) instead of spinning: no frame at all until an input event, a
resize, a dropped file or a changed shader file.
"""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path

from .. import SHADER_DIR
from ..registry.config import ShaderConfig
from ..errors import LookdevError
from ..render.context import is_software, renderer_string
from ..render.headless import load_scene_assets, metadata
from ..mesh.lod import proxy_mesh
from ..render.renderer import Renderer
from ..scene.scene import Scene
from ..registry.parameters import BY_NAME as PARAMS
from .window import Window, screen_size
from .actions import ViewerActions
from .adaptive import ResolutionGovernor
from .dock import DockLayout, dock_layout, window_size_for
from .hotreload import ReloadingProgramCache, ShaderWatcher, errors_text
from .lanes import LaneCompositor
from .state import ViewerState
from .timers import DrawnFrameRate, FrameTimers

_CAMERA_KEYS = ("yaw", "pitch", "distance", "fov_y")
SETTLE_FRAMES = 3        # imgui needs a frame or two after an event to settle hover and layout
IDLE_WAIT_S = 0.25       # the longest sleep on events: the shader watcher's poll interval
REFINE_AFTER_S = 0.1     # a drag held still this long (no input event) refines to the full frame


def reachable_configs(cfg: ShaderConfig, has_env: bool, light_count: int, values: dict) -> set[ShaderConfig]:
    """Every program a lane can need by dragging values alone: `specialise` compiles a term out when its
    parameter sits at its lower bound (specular_scale = 0, sigma = 0, ...). Warming these up front keeps a
    slider drag from ever compiling."""
    def spec(v):
        return cfg.specialise(has_env=has_env, light_count=light_count, params=v)

    base = spec(values)
    flips = []
    for name, value in values.items():
        decl = PARAMS.get(name)
        if decl is None or decl.kind not in ("float", "color"):
            continue
        lo = decl.validate(decl.lo if decl.kind == "float" else (decl.lo,) * 3)
        other = decl.default if value == lo else lo
        if other == value:
            other = decl.validate(decl.hi if decl.kind == "float" else (decl.hi,) * 3)
        if spec({**values, name: other}) != base:
            flips.append((name, other))
    out = set()
    for mask in itertools.product((False, True), repeat=len(flips)):
        alt = dict(values)
        alt.update({name: v for (name, v), on in zip(flips, mask) if on})
        out.add(spec(alt))
    return out


class ViewerApp:
    def __init__(self, scene: Scene | None = None, *, size: tuple[int, int] | None = None, title: str = "lookdev",
                 visible: bool = True, vsync: bool = True, ui: bool = True, shader_root: Path | None = None,
                 fence_every: int | None = None, load_assets: bool = True, warm_up: bool = True,
                 strict: bool = False, layout=None):
        self.strict = strict
        scene = scene or Scene()
        size = size or (scene.width, scene.height)
        window_size = window_size_for(size, screen_size()) if ui else tuple(size)
        self.window = Window(window_size[0], window_size[1], title, visible=visible, vsync=vsync)
        try:
            self._setup(scene, shader_root, fence_every, load_assets, ui, warm_up, layout)
        except BaseException:
            self.window.close()
            raise

    def _setup(self, scene, shader_root, fence_every, load_assets, ui, warm_up, layout=None) -> None:
        self.ctx = self.window.ctx
        self.software = is_software(self.ctx)
        self.renderer_name = renderer_string(self.ctx)
        self.shader_root = Path(shader_root) if shader_root else SHADER_DIR
        if fence_every is None:
            fence_every = 2 if self.software else 0   # fencing stalls a real GPU's pipeline: off by default there
        self.timers = FrameTimers(self.ctx, fence_every=fence_every)
        self.frame_rate = DrawnFrameRate()      # the header's fps: frames that drew a lane, no idle wait
        programs = ReloadingProgramCache(self.ctx, self.shader_root, on_replace=self._forget_program)
        self.renderer = Renderer(self.ctx, programs=programs, timer=self.timers)
        self.watcher = ShaderWatcher(self.shader_root)
        self.state = ViewerState.from_scene(scene)
        if layout is not None:              # a preset's saved lanes (lookdev view --preset, layout_preset.py)
            from .layout_preset import apply_layout

            apply_layout(self.state, layout)
        self.compositor = LaneCompositor(self.ctx, self.renderer)
        self.actions = ViewerActions(self)
        self.home_camera = {k: getattr(scene.camera, k) for k in _CAMERA_KEYS}
        self.state.interactive_scale = None     # adaptive: the governor picks the scale while interacting
        self.governor = ResolutionGovernor()
        self.settle = SETTLE_FRAMES             # frames still to draw before the loop may sleep on events
        self.sleeps = 0                         # turns of the loop that slept instead of drawing
        self.last_scale = 1.0
        self.proxy_while_moving = True          # draw the mesh's decimated proxy while the camera moves
        self._events_seen, self._last_input = self.window.events, time.perf_counter()
        self.always_redraw = False       # benchmarks: redraw every lane every frame
        self.force_interactive = False   # benchmarks and tests: behave as if something were being dragged
        self.warm_up = warm_up
        self.frames = 0
        self.interacting = False
        self.idle = False
        self.last_frame_drew: list[int] = []
        self._last_t = time.perf_counter()
        self._warm_queue: list[ShaderConfig] = []
        self._warm_seen: set = set()
        self._screenshot_n = itertools.count(1)
        if load_assets:
            load_scene_assets(self.renderer, scene, log=self.state.notify)
            self.renderer.set_proxy(proxy_mesh(self.renderer.mesh.mesh))
        self.ui = None
        if ui:
            from .panels import ViewerUI

            self.ui = ViewerUI(self)
            if layout is not None and layout.panel_width is not None:
                self.ui.panel_width = layout.panel_width

    # -- resources ---------------------------------------------------------------------------------------
    def _forget_program(self, program) -> None:
        self.renderer.forget_program(program)
        self.compositor.forget_program(program)

    def window_size(self) -> tuple[int, int]:
        w, h = self.window.framebuffer_size()
        return max(1, w), max(1, h)

    def dock(self) -> DockLayout:
        """Where the panel, the timers and the 3D view sit in the window this frame."""
        if self.ui is None:
            return dock_layout(self.window_size(), None, None)
        return self.ui.dock(self.window_size())

    def view_size(self) -> tuple[int, int]:
        """The 3D view: the window less the docked panel and timers. Lanes tile it; screenshots are its size."""
        return self.dock().view.size

    def poll_shaders(self, force: bool = False):
        changed = self.watcher.poll(force)
        if not changed:
            return None
        report = self.renderer.programs.reload(changed)
        self.compositor.invalidate()
        self._warm_seen.clear()
        if report.failed:
            self.state.notify("shader reload: " + report.summary() + "\n" + errors_text(report.failed), "error")
        else:
            self.state.notify("shader reload: " + report.summary())
        return report

    def shader_error_text(self) -> str | None:
        """The current shader errors, each message once, headed by the programs it hit: a lane's own program by
        its lane and configuration (`lane B (bp-oren-nayar)`), another by its files and the defines that tell it
        apart (lookdev.viewer.hotreload.errors_text)."""
        programs = self.renderer.programs
        if not programs.errors and not programs.never_built:
            return None
        names: dict = {}
        for i, lane in enumerate(self.state.lanes):
            cfg = self.renderer.frame_config(lane.cfg, self.state.lane_scene(i))
            for part_select in (False, True):
                spec = self.renderer.surface_spec(cfg, part_select)
                names.setdefault(spec, []).append(f"lane {chr(65 + i)} ({lane.base}"
                                                  + (", one part)" if part_select else ")"))
        return programs.error_text({spec: " = ".join(labels) for spec, labels in names.items()})

    def image_metadata(self) -> dict[str, str]:
        state = self.state
        index = state.focus
        scene = state.lane_scene(index, self.view_size())
        lane = state.lanes[index]
        label = self.renderer.frame_config(lane.cfg, scene).label()
        meta = metadata(scene, self.renderer_name, label)
        lanes = []
        for i, ln in enumerate(state.lanes):
            s = state.lane_scene(i)
            lanes.append({"lane": chr(ord("A") + i), "config": ln.config_text,
                          "config_label": self.renderer.frame_config(ln.cfg, s).label(),
                          "params": s.settings()["params"], "error": ln.error, "mode": ln.mode})
            ref = self.compositor.references.get(i)
            if ln.mode == "reference" and ref is not None:
                lanes[-1]["reference"] = ref.summary()
        meta["lookdev:source"] = "viewer screenshot"
        meta["lookdev:layout"] = state.layout if len(state.lanes) > 1 else "single"
        meta["lookdev:lighting"] = state.lighting
        meta["lookdev:lanes"] = json.dumps(lanes, sort_keys=True)
        if self.compositor.metrics:
            meta["lookdev:metrics"] = json.dumps({
                chr(ord("A") + k): {"rmse": v[0], "psnr_db": v[1] if v[1] != float("inf") else "inf",
                                    "reference": chr(ord("A") + state.reference)}
                for k, v in self.compositor.metrics.items()})
        return meta

    def next_screenshot_path(self) -> Path:
        stamp = time.strftime("%Y%m%d-%H%M%S")
        return Path.cwd() / f"lookdev-{stamp}-{next(self._screenshot_n)}"

    # -- program warm-up ---------------------------------------------------------------------------------
    def _queue_warm_up(self) -> None:
        has_env = self.renderer.env is not None
        for i, lane in enumerate(self.state.lanes):
            scene = self.state.lane_scene(i)
            marker = (lane.cfg, has_env, len(scene.lights))
            if marker in self._warm_seen:
                continue
            self._warm_seen.add(marker)
            for cfg in reachable_configs(lane.cfg, has_env, len(scene.lights), scene.params.values):
                if cfg not in self._warm_queue:
                    self._warm_queue.append(cfg)

    def _warm_one(self) -> None:
        """Compile at most one program a value drag could need, in a frame where nothing is being dragged."""
        programs = self.renderer.programs
        while self._warm_queue:
            cfg = self._warm_queue.pop(0)
            spec = self.renderer.surface_spec(cfg)
            if spec in programs.programs or spec in programs.never_built:
                continue
            try:
                self.renderer.surface_program(cfg)
            except LookdevError:
                pass          # the lane's own draw reports it
            return

    # -- the frame ---------------------------------------------------------------------------------------
    def frame(self, block: bool = False, capture_window: bool = False) -> None:
        """One frame. `capture_window` keeps the window's pixels (view and interface) in `window_image`."""
        now = time.perf_counter()
        dt, self._last_t = min(now - self._last_t, 0.25), now
        self.window.make_current()
        if block:
            self.window.wait(0.1)
        else:
            self.window.poll()
        t_start = time.perf_counter()
        dropped = self.window.take_dropped()
        if dropped:
            self.actions.drop(dropped)
        self.poll_shaders()
        interacting = False
        if self.ui is not None:
            self.ui.begin_frame()
            try:
                self.ui.build(dt)
            except Exception as exc:    # a bug in a panel must not take the session (and its work) down
                if self.strict:
                    raise
                self.state.notify(f"interface error: {type(exc).__name__}: {exc}", "error")
            interacting = self.ui.interacting
        interacting = interacting or self.force_interactive or self.state.turntable
        if self.state.turntable:
            self.state.scene.camera.orbit(self.state.turntable_speed * dt, 0.0)
        self.interacting = interacting
        moved = self.ui is not None and self.ui.pointer_moved
        if self.window.events != self._events_seen or moved:
            self._events_seen, self._last_input = self.window.events, now
        held_still = (interacting and not self.state.turntable and not self.force_interactive
                      and now - self._last_input > REFINE_AFTER_S)
        interacting = interacting and not held_still     # for the scale and the proxy: the full frame
        scale = self.interaction_scale() if interacting else 1.0
        camera = tuple(getattr(self.state.scene.camera, k) for k in _CAMERA_KEYS)
        moving = interacting and camera != getattr(self, "_last_camera", camera)
        self._last_camera = camera
        # the proxy while the camera moves (the geometry pass is redrawn anyway); held through the
        # interaction so that a pause in the drag does not switch meshes back and forth
        self.renderer.use_proxy = self.proxy_while_moving and interacting and (moving or self.renderer.use_proxy)
        timers = self.timers
        dock = self.dock()
        window = dock.window
        view = dock.view
        timers.begin_frame()
        with timers.section("frame"):
            drawn = self.compositor.render(self.state, view.size, scale, timers, force=self.always_redraw,
                                           origin=view.gl_origin(window[1]),
                                           budget_ms=self.reference_budget_ms(interacting), interacting=interacting)
            with timers.section("present"):
                self.ctx.screen.use()
                self._clear_uncovered(dock)
                self.compositor.present(self.state)
            if self.ui is not None:
                with timers.section("interface"):
                    self.ui.render()
        timers.end_frame()
        if capture_window:
            import numpy as np

            self.ctx.screen.use()
            w, h = window
            data = self.ctx.screen.read(viewport=(0, 0, w, h), components=3)
            self.window_image = np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1].copy()
        self.window.swap()
        timers.presented()
        if drawn:
            self.frame_rate.add((time.perf_counter() - t_start) * 1e3)
        if interacting or not drawn:
            self.governor.observe((time.perf_counter() - t_start) * 1e3, scale, bool(drawn))
        self.last_scale = scale
        self.last_frame_drew = drawn
        self.frames += 1
        self.idle = not drawn and not interacting and not self.state.turntable
        if self.warm_up:
            self._queue_warm_up()
            if not self.interacting:
                self._warm_one()

    def _clear_uncovered(self, dock: DockLayout) -> None:
        """Clear what neither a lane nor an opaque dock covers this frame (a software rasteriser pays for
        every pixel cleared): the whole window in the first frames and without an interface, else the view
        only where the lanes leave a gap (three lanes in a 2x2 grid, a rounding column)."""
        view = dock.view
        covered = sum(p.rect()[2] * p.rect()[3] for p in self.compositor.placements)
        if self.ui is None or self.frames < SETTLE_FRAMES:
            self.ctx.screen.clear(0.0, 0.0, 0.0, 1.0)
        elif covered < view.w * view.h:
            x, y = view.gl_origin(dock.window[1])
            self.ctx.scissor = (x, y, view.w, view.h)
            self.ctx.screen.clear(0.0, 0.0, 0.0, 1.0)
            self.ctx.scissor = None

    def reference_budget_ms(self, interacting: bool = False) -> float:
        """The time a frame may spend on its lanes (reference lanes take what the real-time lanes leave): the
        governor's frame budget less the measured cost of a frame that draws no lane (interface, blits, swap).
        When nothing is being dragged only the reference lanes draw: then at least half the frame budget and
        at least that frame cost (half the frame or more integrates; an input waits at most one such frame,
        after which a reference lane draws only its placeholder while the interaction lasts)."""
        g = self.governor
        budget = g.budget_ms - min(g.fixed_ms or 0.0, 0.8 * g.budget_ms)
        return budget if interacting else max(budget, 0.5 * g.budget_ms, g.fixed_ms or 0.0)

    def interaction_scale(self) -> float:
        """The render scale while the user interacts: the governor's (adaptive) or the one the panel fixed."""
        fixed = self.state.interactive_scale
        return self.governor.choose() if fixed is None else float(fixed)

    def step(self) -> bool:
        """One turn of the loop: a frame, or, when nothing changes, a sleep until an event (input, a resize, a
        dropped file) or a changed shader file. Returns whether a frame was drawn."""
        if self.idle and not self._warm_queue and self.settle <= 0 and not self.input_pending():
            events = self.window.events
            self.window.wait(IDLE_WAIT_S)
            if self.window.events == events and not self.window.dropped and self.poll_shaders() is None:
                self.sleeps += 1
                return False
            self.settle = SETTLE_FRAMES
        events = self.window.events
        self.frame()
        # an event the frame itself polled (a click's release, a typed key) gets its settling frames too
        settled = self.idle and self.window.events == events
        self.settle = self.settle - 1 if settled else SETTLE_FRAMES
        return True

    def input_pending(self) -> bool:
        """Input imgui has queued and not yet processed: it trickles a frame's events over several frames (a
        click's press and release, each typed character), so the loop draws until the queue is empty rather
        than sleeping with a click or typed text waiting for the next event."""
        return self.ui is not None and self.ui.input_pending()

    def run(self, max_frames: int | None = None, max_seconds: float | None = None) -> int:
        """The frame loop until the window closes, `max_frames` turns of the loop (frames or sleeps) were
        taken or `max_seconds` passed; returns the frames drawn."""
        n = turns = 0
        stop = None if max_seconds is None else time.perf_counter() + max_seconds
        while not self.window.should_close():
            n += self.step()
            turns += 1
            if max_frames is not None and turns >= max_frames:
                break
            if stop is not None and time.perf_counter() >= stop:
                break
        return n

    def close(self) -> None:
        if getattr(self, "_closed", False):
            return
        self._closed = True
        self.window.make_current()    # the releases below are the window context's (headless work may have run)
        if self.ui is not None:
            self.ui.shutdown()
        self.compositor.release()
        self.timers.release()
        self.renderer.set_environment(None)
        self.window.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def run_viewer(scene: Scene, size: tuple[int, int] | None = None, shader_root: Path | None = None,
               max_frames: int | None = None, layout=None) -> int:
    app = ViewerApp(scene, size=size, shader_root=shader_root, layout=layout)
    try:
        app.run(max_frames)
    finally:
        app.close()
    return 0

"""The viewer's controller: every change the interface makes goes through one of these methods.

The imgui callbacks (lookdev/viewer/panels.py), the keyboard and drag-and-drop call them, and so do the tests
and the benchmark, so what a test drives is what a click does. A method that fails on the user's input (a
value out of range, a file that does not load) leaves the state as it was, posts an error message the
interface shows, and returns False; on success it returns True (or what it made).

Values (`set_param`) only write into the lanes' `ParamValues`: no program is looked up or compiled. Structural
choices (`set_choice`) build a new `ShaderConfig`; the program cache selects or compiles its program at the
next draw.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import LookdevError
from ..scene.scene import MESH_EXTS
from ..shading.tonemap import TONEMAPPERS
from .state import LANE_CHOICES, LAYOUTS, LIGHTING_LOCKS

ENV_EXTS = (".exr", ".hdr", ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".pfm")
PRESET_EXTS = (".toml",)


class ViewerActions:
    def __init__(self, app):
        self.app = app

    @property
    def state(self):
        return self.app.state

    def _fail(self, what: str, exc: Exception) -> bool:
        self.state.notify(f"{what}: {exc}", "error")
        return False

    # -- values and structure ---------------------------------------------------------------------------
    def set_param(self, lane: int, name: str, value: Any) -> bool:
        """A slider, colour picker or checkbox: validate through the declaration and write the value."""
        try:
            self.state.set_param(lane, name, value)
        except LookdevError as exc:
            return self._fail(f"{name}", exc)
        return True

    def set_choice(self, lane: int, name: str, value: Any) -> bool:
        """A combo. Per lane: `config` (a named configuration) and the structural choices of ShaderConfig
        (diffuse, absorption, bottom_fresnel, sh_bands, sh_diffuse, layer_solo, debug_view, ...). Shared:
        `tonemap`, `background` (shown/blurred/hidden), `lighting` (world/camera), `layout`."""
        try:
            if name == "config":
                self.state.lane(lane).switch_config(value)
            elif name == "mode":
                self.state.lane(lane).set_mode(value)
                if value == "reference":
                    self.state.reference = lane     # the difference view compares against the ground truth
            elif name in LANE_CHOICES:
                self.state.lane(lane).set_choice(name, value)
            elif name == "tonemap":
                if value not in TONEMAPPERS:
                    raise LookdevError(f"must be one of {', '.join(TONEMAPPERS)}, got {value!r}")
                self.state.scene.tonemap = value
            elif name == "background":
                self.state.set_background_mode(value)
            elif name == "lighting":
                if value not in LIGHTING_LOCKS:
                    raise LookdevError(f"must be one of {', '.join(LIGHTING_LOCKS)}, got {value!r}")
                self.state.lighting = value
            elif name == "layout":
                return self.set_layout(value)
            else:
                raise LookdevError(f"unknown choice; known: config, mode, {', '.join(LANE_CHOICES)}, tonemap, "
                                   "background, lighting, layout")
        except LookdevError as exc:
            return self._fail(f"{name}", exc)
        return True

    def link(self, name: str, on: bool, source: int | None = None) -> bool:
        try:
            self.state.link(name, on, source)
        except LookdevError as exc:
            return self._fail(f"link {name}", exc)
        return True

    def link_all(self, on: bool, source: int | None = None) -> bool:
        for name in list(self.state.lanes[0].params.decls):
            self.state.link(name, on, source)
        return True

    # -- lanes and layout -------------------------------------------------------------------------------
    def add_lane(self, config: str | None = None) -> int | None:
        """A new lane: a copy of the focused lane's values, with `config` (NAME or NAME:choice=value) or the
        focused lane's configuration. Returns its index."""
        try:
            index = self.state.add_lane(config)
        except LookdevError as exc:
            self._fail("add lane", exc)
            return None
        self.state.focus = index
        return index

    def remove_lane(self, lane: int) -> bool:
        try:
            self.state.remove_lane(lane)
        except LookdevError as exc:
            return self._fail("remove lane", exc)
        return True

    def set_layout(self, layout: str) -> bool:
        if layout not in LAYOUTS:
            return self._fail("layout", LookdevError(f"must be one of {', '.join(LAYOUTS)}, got {layout!r}"))
        self.state.layout = layout
        return True

    def set_wipe(self, fraction: float) -> bool:
        self.state.wipe = min(max(float(fraction), 0.0), 1.0)
        return True

    def set_wipe_lanes(self, a: int, b: int) -> bool:
        try:
            self.state.lane(a), self.state.lane(b)
        except LookdevError as exc:
            return self._fail("wipe lanes", exc)
        self.state.wipe_lanes = (a, b)
        return True

    def set_reference(self, lane: int) -> bool:
        try:
            self.state.lane(lane)
        except LookdevError as exc:
            return self._fail("reference lane", exc)
        self.state.reference = lane
        return True

    def set_baseline(self, lane: int) -> bool:
        try:
            self.state.lane(lane)
        except LookdevError as exc:
            return self._fail("baseline lane", exc)
        self.state.baseline = lane
        return True

    def set_reference_noise(self, noise: float) -> bool:
        """The relative noise at which reference lanes stop accumulating (they restart towards a new one)."""
        try:
            self.state.set_reference_noise(noise)
        except LookdevError as exc:
            return self._fail("reference noise", exc)
        return True

    def set_diff_gain(self, gain: float) -> bool:
        self.state.diff_gain = min(max(float(gain), 0.1), 1000.0)
        return True

    def focus(self, lane: int) -> bool:
        self.state.lane(lane)
        self.state.focus = lane
        return True

    # -- camera and environment -------------------------------------------------------------------------
    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        self.state.scene.camera.orbit(d_yaw, d_pitch)

    def zoom(self, factor: float) -> None:
        self.state.scene.camera.zoom(factor)

    def reset_camera(self) -> None:
        """Reset the framing: the camera the session started with (the scene file's, or the default)."""
        cam = self.state.scene.camera
        for k, v in self.app.home_camera.items():
            setattr(cam, k, v)

    def set_turntable(self, on: bool, speed: float | None = None) -> None:
        self.state.turntable = bool(on)
        if speed is not None:
            self.state.turntable_speed = float(speed)

    def rotate_environment(self, d_degrees: float) -> bool:
        """Environment rotation by drag: a value change like the slider's (all linked lanes)."""
        lane = self.state.focus
        value = (self.state.lanes[lane].params["env_rotation"] + d_degrees + 180.0) % 360.0 - 180.0
        return self.set_param(lane, "env_rotation", value)

    def set_aa_motion(self, mode: str) -> None:
        """The filter of a one-sample image (while moving, before accumulation): none | fxaa."""
        from ..scene.supersample import AA_MOTION

        if mode not in AA_MOTION:
            raise LookdevError(f"aa_motion must be one of {', '.join(AA_MOTION)}, got {mode!r}")
        self.state.scene.aa_motion = mode

    def set_still_samples(self, samples: int) -> None:
        """The jittered samples per pixel a still view accumulates (1: none); a lane beyond it stops."""
        from ..scene.supersample import SAMPLES

        self.state.still_samples = SAMPLES.check(samples, "still samples")

    def set_interactive_scale(self, scale: float | None) -> None:
        """The render scale while interacting: a fraction of full resolution, or None for adaptive."""
        self.state.interactive_scale = None if scale is None else min(max(float(scale), 0.125), 1.0)

    # -- files ------------------------------------------------------------------------------------------
    def load_mesh(self, path: str) -> bool:
        """Load a mesh file (or a bundled name); on failure the current mesh stays and a message says why."""
        from ..mesh.load import load_mesh
        from ..scene.scene import ASSET_DIR, resolve_asset
        from ..mesh.upaxis import oriented

        try:
            resolved = resolve_asset(str(path), ASSET_DIR / "meshes", ".ply", Path.cwd(), "mesh")
            mesh = oriented(load_mesh(resolved), self.state.scene.up)
        except Exception as exc:   # a loader's own error or anything a corrupt file provokes
            return self._fail(f"cannot load mesh '{path}' (the current mesh is kept)", exc)
        from ..mesh.lod import proxy_mesh

        self.app.renderer.set_mesh(mesh)
        self.app.renderer.set_proxy(proxy_mesh(mesh))
        self.state.scene.mesh = str(resolved) if Path(str(path)).suffix else str(path)
        self.state.scene.base_dir = Path.cwd()
        self.state.notify(f"mesh {Path(str(resolved)).name}: {mesh.summary() if hasattr(mesh, 'summary') else ''}")
        from ..mesh.parts import mesh_notes

        for note in mesh_notes(mesh, self.state.scene.mesh_materials):
            self.state.notify(f"note: {note}")
        return True

    def set_up(self, up: str) -> bool:
        """The mesh's up axis (y or z): the current mesh is loaded again, turned; on failure nothing changes."""
        from ..mesh.upaxis import check_up

        scene = self.state.scene
        try:
            check_up(up, scene.mesh_path())
        except LookdevError as exc:
            return self._fail("up axis", exc)
        old, scene.up = scene.up, up
        if not self.load_mesh(str(scene.mesh_path())):
            scene.up = old
            return False
        self.app.compositor.invalidate()
        return True

    def load_environment(self, path: str) -> bool:
        """Load an environment (a file, a bundled name, or 'none'); on failure the current one stays."""
        from ..scene.scene import HDRI_DIR, resolve_asset

        if str(path).lower() == "none":
            self.app.renderer.set_environment(None)
            self.state.scene.environment = None
            self.state.notify("environment: none (grey background, direct lights only)")
            return True
        from ..environment.image import load_environment

        try:
            resolved = resolve_asset(str(path), HDRI_DIR, ".exr", Path.cwd(), "environment")
            env = load_environment(resolved)
        except Exception as exc:
            return self._fail(f"cannot load environment '{path}' (the current one is kept)", exc)
        self.app.renderer.set_environment(env)
        self.state.scene.environment = str(resolved) if Path(str(path)).suffix else str(path)
        self.state.scene.base_dir = Path.cwd()
        fixed = getattr(env, "fixed", {}) or {}
        note = f" ({env.summary()})" if any(fixed.values()) and hasattr(env, "summary") else ""
        if getattr(env, "reduced_from", None):
            note += f" ({env.reduction_note()})"
        self.state.notify(f"environment {Path(str(resolved)).name}{note}")
        return True

    def drop(self, paths: list[str]) -> None:
        """Files dropped on the window: meshes, environments and presets by extension."""
        for path in paths:
            ext = Path(path).suffix.lower()
            if ext in MESH_EXTS:
                self.load_mesh(path)
            elif ext in ENV_EXTS:
                self.load_environment(path)
            elif ext in PRESET_EXTS:
                self.load_preset(path)
            else:
                self.state.notify(f"cannot use dropped file '{path}': not a mesh ({', '.join(MESH_EXTS)}), an "
                                  f"environment ({', '.join(ENV_EXTS)}) or a preset (.toml)", "error")

    # -- presets ----------------------------------------------------------------------------------------
    def save_preset(self, name_or_path: str, lane: int | None = None) -> Path | None:
        from ..scene.presets import save_preset
        from .layout_preset import layout_toml

        ui = self.app.ui
        try:
            path = save_preset(self.state.snapshot_scene(lane), name_or_path,
                               extra=layout_toml(self.state, ui.panel_width if ui is not None else None))
        except (LookdevError, OSError) as exc:
            self._fail(f"cannot save preset '{name_or_path}'", exc)
            return None
        self.state.notify(f"saved preset {path}")
        return path

    def export_material(self, path: str, lane: int | None = None) -> Path | None:
        """Export the focused lane's material (lookdev/interchange/export.py): the format from the extension
        (.gltf, .mtlx OpenPBR, .usda); notes go to the message log; an output that is an input writes nothing."""
        from ..interchange.export import FORMATS, plan, write
        from ..scene.inputs import scene_inputs

        target = Path(str(path)).expanduser()
        fmt = {ext: name for name, ext in FORMATS.items()}.get(target.suffix.lower())
        scene = self.state.snapshot_scene(lane)
        try:
            if fmt is None:
                raise LookdevError(f"the file must end in {', '.join(FORMATS.values())}")
            export = plan(scene, fmt, target)
            write(export, scene_inputs(scene))
        except (LookdevError, OSError) as exc:
            self._fail(f"cannot export '{path}' (nothing written)", exc)
            return None
        for note in export.notes:
            self.state.notify(f"export note: {note}")
        self.state.notify(f"exported {target}")
        return target

    def load_preset(self, name_or_path: str, lane: int | None = None) -> bool:
        """Apply a preset to the focused lane (config and values; linked values reach every lane) and to the
        shared view; a preset that does not validate changes nothing."""
        from ..scene.presets import load_preset
        from .layout_preset import apply_layout, preset_layout

        index = self.state.focus if lane is None else lane
        trial = self.state.snapshot_scene(index)
        try:
            load_preset(str(name_or_path), trial)
            plan = preset_layout(str(name_or_path), trial)
        except LookdevError as exc:
            return self._fail(f"cannot load preset '{name_or_path}' (nothing changed)", exc)
        state = self.state
        turned = trial.up != state.scene.up
        state.scene.up = trial.up
        for what, new_fn, cur_fn, loader in (("mesh", trial.mesh_path, state.scene.mesh_path, self.load_mesh),
                                              ("environment", trial.environment_path,
                                               state.scene.environment_path, self.load_environment)):
            try:
                new = new_fn()
            except LookdevError as exc:
                self._fail(f"preset {name_or_path}: {what} not loaded (the current one is kept)", exc)
                continue
            try:
                cur = cur_fn()
            except LookdevError:
                cur = "?"
            if new != cur or (turned and what == "mesh"):
                loader("none" if new is None else str(new))
        lane_obj = state.lane(index)
        lane_obj.base, lane_obj.cfg = trial.config.base, trial.config.cfg
        for name, value in trial.params.values.items():
            state.set_param(index, name, value)
        for k in ("yaw", "pitch", "distance", "fov_y"):
            setattr(state.scene.camera, k, getattr(trial.camera, k))
        state.scene.lights = trial.lights
        state.scene.tonemap = trial.tonemap
        state.scene.background = trial.background
        state.scene.width, state.scene.height = trial.width, trial.height
        if plan is not None:
            apply_layout(state, plan)
            if plan.panel_width is not None and self.app.ui is not None:
                self.app.ui.panel_width = plan.panel_width
            self.app.compositor.invalidate()
            state.notify(f"preset {name_or_path}: {len(state.lanes)} lane(s), {state.layout} layout")
            return True
        state.notify(f"preset {name_or_path} applied to lane {chr(ord('A') + index)}")
        return True

    # -- screenshots and shaders ------------------------------------------------------------------------
    def screenshot(self, path: str | Path | None = None) -> list[Path] | None:
        """The view as shown (interface excluded): a PNG (sRGB, as displayed) and a linear EXR next to it,
        both carrying the settings, configurations, environment and version in their metadata."""
        from ..io.images import write_exr_atomic, write_png_atomic

        app = self.app
        base = Path(path) if path else app.next_screenshot_path()
        if base.suffix.lower() in (".png", ".exr"):
            base = base.with_suffix("")
        try:
            if not base.parent.is_dir():
                raise LookdevError(f"folder '{base.parent}' does not exist")
            ldr, hdr = app.compositor.capture(self.state, app.view_size())
            meta = app.image_metadata()
            png = write_png_atomic(base.with_suffix(".png"), ldr, meta)
            exr = write_exr_atomic(base.with_suffix(".exr"), hdr, meta)
        except (LookdevError, OSError) as exc:
            self._fail("screenshot not written", exc)
            return None
        self.state.notify(f"screenshot {png} + {exr.name}")
        return [Path(png), Path(exr)]

    def reload_shaders(self) -> None:
        self.app.poll_shaders(force=True)

    def report(self) -> str:
        return json.dumps(self.app.timers.report(), indent=2)

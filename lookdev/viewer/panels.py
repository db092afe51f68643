"""The imgui interface: the side panel (lanes, configuration, parameters, maps, scene, files, errors), the
view's navigation and the keyboard. Widgets for parameters are generated from their declarations
(lookdev/viewer/widgets.py); structural choices are combos built from their declarations (lookdev/registry/models.py),
shown where they apply. Every widget calls `ViewerActions`; nothing here touches the state directly.

Drawn beside the panel: the timers dock (lookdev/viewer/timers_window.py), each lane's overlay (its name and
configuration, the wipe line, its error: lookdev/viewer/lane_overlays.py) and the error overlay
(lookdev/viewer/overlay.py).
"""

from __future__ import annotations

from dataclasses import replace

from .. import ASSET_DIR, HDRI_DIR
from ..registry.config import CONFIGS, USER_CHOICES, used_param_decls
from ..reference.render import NOISE_RANGE
from ..scene.supersample import AA_MOTION
from ..shading.tonemap import TONEMAPPERS

STILL_SAMPLES_MAX = 256       # the panel's slider; a scene file or --samples may ask for up to SAMPLES.hi
from ..mesh.upaxis import UP_AXES
from .dock import PANEL_WIDTH, TIMERS_HEIGHT, DockLayout, clamp_panel_width, dock_layout
from .lane_overlays import lane_cells  # noqa: F401  (importable from here)
from .lane_overlays import lane_overlays
from .overlay import ErrorOverlay
from .state import BACKGROUND_MODES, LANE_MODES, LAYOUTS, LIGHTING_LOCKS, MAX_LANES
from .timers_window import timers_window
from .widgets import ITEM_RECTS, combo, param_widget

GROUP_ORDER = ("material", "coat", "light", "environment", "view")
GROUP_TITLES = {"material": "Material", "coat": "Coat (top layer)", "light": "Lights",
                "environment": "Environment", "view": "View"}
WIPE_GRAB_PX = 6.0


class ViewerUI:
    def __init__(self, app):
        from imgui_bundle import imgui, implot

        self.imgui, self.implot = imgui, implot
        self.app = app
        self.context = imgui.create_context()
        self.plot_context = implot.create_context()
        io = imgui.get_io()
        io.set_ini_filename(None)      # no imgui.ini in the user's folder
        io.config_flags |= imgui.ConfigFlags_.nav_enable_keyboard
        imgui.style_colors_dark()
        imgui.backends.glfw_init_for_opengl(app.window.address, True)
        imgui.backends.opengl3_init("#version 410")
        self.interacting = False
        self.mesh_text = ""
        self.env_text = ""
        self.preset_text = "my-look"
        self.shot_text = ""
        self.export_text = "look.mtlx"
        self.dragging_wipe = False
        self.pointer_moved = False         # the pointer or the wheel moved this frame (a drag held still: not)
        self.show_timers = True
        self.timers_fit: dict = {}         # what the timers strip measured of its fit (timers_window)
        self.panel_width = PANEL_WIDTH     # resizable by the panel's right edge
        self.error_overlay = ErrorOverlay()
        self.expand_all = False        # tests: open every section so every widget is built
        self.focus_field: str | None = None   # tests: give the keyboard to this text field next frame ("mesh file")
        self.show_demo = False
        from .maps_panel import MapsPanel

        self.maps_panel = MapsPanel(app)     # texture maps and mesh parts

    # -- frame plumbing ---------------------------------------------------------------------------------
    def begin_frame(self) -> None:
        imgui = self.imgui
        imgui.backends.opengl3_new_frame()
        imgui.backends.glfw_new_frame()
        imgui.new_frame()

    def input_pending(self) -> bool:
        """Whether imgui holds input events it has not processed yet (lookdev.viewer.app.ViewerApp.input_pending)."""
        return self.imgui.get_current_context().input_events_queue.size() > 0

    def render(self) -> None:
        imgui = self.imgui
        imgui.render()
        self.app.ctx.screen.use()
        imgui.backends.opengl3_render_draw_data(imgui.get_draw_data())

    def shutdown(self) -> None:
        imgui = self.imgui
        imgui.backends.opengl3_shutdown()
        imgui.backends.glfw_shutdown()
        self.implot.destroy_context(self.plot_context)
        imgui.destroy_context(self.context)

    # -- the interface ----------------------------------------------------------------------------------
    def dock(self, window: tuple[int, int]) -> DockLayout:
        return dock_layout(window, self.panel_width, TIMERS_HEIGHT if self.show_timers else None)

    def _window_size(self) -> tuple[int, int]:
        size = self.imgui.get_io().display_size
        return int(size.x), int(size.y)

    def build(self, dt: float) -> None:
        imgui = self.imgui
        layout = self.dock(self._window_size())
        self._navigate(layout.view)
        self._keys()
        panel = layout.panel
        imgui.set_next_window_pos((panel.x, panel.y), imgui.Cond_.always)
        imgui.set_next_window_size((panel.w, panel.h), imgui.Cond_.always)
        imgui.set_next_window_size_constraints((min(panel.w, 320), panel.h), (max(panel.w, 900), panel.h))
        flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_title_bar
        imgui.set_next_window_bg_alpha(1.0)        # opaque: the window behind a dock is never cleared
        imgui.begin("lookdev", None, flags)
        width = imgui.get_window_width()
        if abs(width - panel.w) >= 1:              # dragged by its right edge
            self.panel_width = clamp_panel_width(width)
        imgui.push_item_width(-imgui.get_font_size() * 10.5)   # room for the longest label, "background_blur"
        self._header()
        if self._section_header("Lanes", True):
            self._lanes_panel()
        if self._section_header("Configuration", True):
            self._config_panel()
        self._params_panel()
        if self._section_header("Maps and parts"):
            self.maps_panel.draw(imgui)
        if self._section_header("Scene and view"):
            self._scene_panel()
        if self._section_header("Presets and screenshots"):
            self._files_panel()
        self._errors_panel()
        imgui.pop_item_width()
        imgui.end()
        if self.show_timers and layout.timers is not None:
            self.timers_fit = timers_window(imgui, self.implot, self.app, layout.timers)
        lane_overlays(imgui, self.app, layout.view)
        self.error_overlay.build(imgui, self.app, layout.view)
        self.interacting = imgui.is_any_item_active() or self._view_dragging or self.dragging_wipe
        io = imgui.get_io()
        self.pointer_moved = bool(io.mouse_delta.x or io.mouse_delta.y or io.mouse_wheel or io.mouse_wheel_h)

    def _section_header(self, title: str, default_open: bool = False) -> bool:
        imgui = self.imgui
        if self.expand_all:
            imgui.set_next_item_open(True)
        return imgui.collapsing_header(title, imgui.TreeNodeFlags_.default_open if default_open else 0)

    def _header(self) -> None:
        imgui, app = self.imgui, self.app
        imgui.text_wrapped(app.renderer_name)
        drew = ", ".join(chr(65 + i) for i in app.last_frame_drew) or "nothing (unchanged)"
        if app.last_frame_drew and app.last_scale != 1.0:
            drew += f" at {app.last_scale:.2f} scale" + (" (proxy mesh)" if app.renderer.use_proxy else "")
        imgui.text(app.frame_rate.text())
        imgui.set_item_tooltip("frames that drew a lane, each from its start to its present; the idle loop's "
                               "waits are not counted (the timers' present interval includes them)")
        imgui.text(f"drew: {drew}")
        if app.software:
            imgui.text_colored((1.0, 0.75, 0.3, 1.0), "software renderer: GPU timer queries untrustworthy")

    def _lanes_panel(self) -> None:
        imgui, state, act = self.imgui, self.app.state, self.app.actions
        for i, lane in enumerate(state.lanes):
            imgui.push_id(f"lane{i}")
            if len(state.lanes) > 1:
                imgui.set_next_item_allow_overlap()      # the row's "x" drawn over it takes its own clicks
            clicked, _ = imgui.selectable(lane.label(i), state.focus == i)
            if clicked:
                act.focus(i)
            imgui.set_item_tooltip(CONFIGS[lane.base][1])
            if len(state.lanes) > 1:
                imgui.same_line(imgui.get_window_width() - 30)
                if imgui.small_button("x"):
                    act.remove_lane(i)
                lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
                ITEM_RECTS[f"remove lane {i}"] = (lo.x, lo.y, hi.x, hi.y)
            imgui.pop_id()
        if len(state.lanes) < MAX_LANES:
            if imgui.begin_combo("##add", "add a lane..."):
                for name, (_, doc) in CONFIGS.items():
                    if imgui.selectable(name, False)[0]:
                        act.add_lane(name)
                    imgui.set_item_tooltip(doc)
                imgui.end_combo()
            imgui.same_line()
            if imgui.button("duplicate"):
                act.add_lane()
            imgui.set_item_tooltip("a new lane with the focused lane's configuration and values")
        if len(state.lanes) < 2:
            return
        changed, layout = combo(imgui, "layout", state.layout, LAYOUTS,
                                 "grid: side by side; wipe: two lanes split by a draggable line; "
                                 "difference: heat map of each lane against the reference")
        if changed:
            act.set_layout(layout)
        names = [chr(65 + i) for i in range(len(state.lanes))]
        if state.layout == "wipe":
            a, b = state.wipe_lanes
            ca, a = imgui.combo("left", a, names)
            cb, b = imgui.combo("right", b, names)
            if ca or cb:
                act.set_wipe_lanes(a, b)
            changed, wipe = imgui.slider_float("wipe", state.wipe, 0.0, 1.0)
            if changed:
                act.set_wipe(wipe)
        else:
            changed, ref = imgui.combo("reference", state.reference, names)
            if changed:
                act.set_reference(ref)
            if state.layout == "difference":
                changed, gain = imgui.slider_float("heat gain", state.diff_gain, 0.5, 100.0, "%.1f",
                                                   imgui.SliderFlags_.logarithmic)
                if changed:
                    act.set_diff_gain(gain)
                imgui.set_item_tooltip("heat = RMS over RGB of the display-referred difference x gain "
                                       "(black: equal, white: >= 1/gain)")
            metrics = self.app.compositor.metrics
            for i in range(len(state.lanes)):
                if i == state.reference:
                    continue
                m = metrics.get(i)
                text = (f"{names[i]} vs {names[state.reference]}: RMSE {m[0]:.5f}  PSNR "
                        + ("inf (identical)" if m[1] == float("inf") else f"{m[1]:.2f} dB")) if m else \
                    f"{names[i]} vs {names[state.reference]}: ..."
                imgui.text(text)
            imgui.text_disabled("RMSE/PSNR: display-referred sRGB in [0, 1], RGB")
        changed, on = imgui.checkbox("link all parameters", set(state.linked) >= set(state.lanes[0].params.decls))
        imgui.set_item_tooltip("linked parameters are shared by every lane; untick to give lanes their own values "
                               "(per parameter: the box left of each slider)")
        if changed:
            act.link_all(on)

    def _config_panel(self) -> None:
        imgui, app = self.imgui, self.app
        state, act = app.state, app.actions
        i = state.focus
        lane = state.lanes[i]
        imgui.align_text_to_frame_padding()
        imgui.text(f"lane {chr(65 + i)}")
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_font_size() * 7.0)
        changed, mode = combo(imgui, "##mode", lane.mode, LANE_MODES,
                               "realtime: the configuration's program; reference: its ground truth by progressive "
                               "GPU Monte Carlo of the environment (restarts on any change)")
        if changed:
            act.set_choice(i, "mode", mode)
        changed, base = combo(imgui, "configuration", lane.base, CONFIGS, CONFIGS[lane.base][1])
        if changed:
            act.set_choice(i, "config", base)
        if any(ln.mode == "reference" for ln in state.lanes):
            changed, noise = imgui.slider_float("noise target", state.reference_noise, NOISE_RANGE[0],
                                                NOISE_RANGE[1], "%.4f", imgui.SliderFlags_.logarithmic)
            if changed:
                act.set_reference_noise(noise)
            imgui.set_item_tooltip("a reference lane stops at this relative RMS noise (batch-means standard "
                                   "error over the image RMS), as lookdev render --reference --noise")
        cfg = lane.cfg
        changed, layered = imgui.checkbox("layered", cfg.layered)
        if changed:
            act.set_choice(i, "layered", layered)
        in_scene = replace(cfg, has_env=app.renderer.env is not None)   # no environment: no environment choices
        for choice in USER_CHOICES:  # the widgets of the choices that apply (lookdev/registry/models.py)
            if not choice.applies(in_scene) or choice.name == "layered":
                continue
            if choice.kind == "enum":
                changed, value = combo(imgui, choice.name, getattr(cfg, choice.name), choice.names, choice.doc)
            elif choice.kind == "bool":
                changed, value = imgui.checkbox(choice.name, bool(getattr(cfg, choice.name)))
                imgui.set_item_tooltip(choice.doc)
            else:
                continue
            lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
            ITEM_RECTS[choice.name] = (lo.x, lo.y, hi.x, hi.y)
            if changed:
                act.set_choice(i, choice.name, value)
        if app.renderer.env is not None:
            changed, band = combo(imgui, "sh_bands", str(cfg.sh_bands), ("2", "3", "4", "5"),
                                   "spherical-harmonic bands of the diffuse environment lighting")
            if changed:
                act.set_choice(i, "sh_bands", int(band))
        imgui.text_disabled(lane.config_text)

    def _params_panel(self) -> None:
        imgui, app = self.imgui, self.app
        state, act = app.state, app.actions
        i = state.focus
        lane = state.lanes[i]
        scene = state.scene
        # the declarations of the configuration (values never hide their own slider: no value specialisation)
        cfg = lane.cfg.specialise(has_env=app.renderer.env is not None, light_count=len(scene.lights), params={})
        decls = used_param_decls(cfg)
        many = len(state.lanes) > 1
        for group in GROUP_ORDER:
            members = [d for d in decls if d.group == group]
            if not members:
                continue
            if not self._section_header(GROUP_TITLES[group], True):
                continue
            for decl in members:
                imgui.push_id(decl.name)
                if many:
                    linked = decl.name in state.linked
                    changed, on = imgui.checkbox("##link", linked)
                    imgui.set_item_tooltip("linked: the value is shared by every lane" if linked else
                                           "unlinked: this lane has its own value (tick to copy it to all)")
                    if changed:
                        act.link(decl.name, on, i)
                    imgui.same_line()
                changed, value = param_widget(imgui, decl, lane.params[decl.name], decl.name)
                if changed:
                    act.set_param(i, decl.name, value)
                self.maps_panel.map_button(imgui, decl.name)
                imgui.pop_id()

    def _scene_panel(self) -> None:
        imgui, app = self.imgui, self.app
        state, act = app.state, app.actions
        scene = state.scene
        changed, mode = combo(imgui, "background", state.background_mode, BACKGROUND_MODES,
                               "the environment behind the mesh: sharp, blurred (background_blur) or hidden")
        if changed:
            act.set_choice(0, "background", mode)
        changed, lock = combo(imgui, "lighting", state.lighting, LIGHTING_LOCKS,
                               "lighting (environment and lights) fixed in the world, or turning with the "
                               "camera's orbit")
        if changed:
            act.set_choice(0, "lighting", lock)
        changed, tm = combo(imgui, "tone mapper", scene.tonemap, TONEMAPPERS)
        if changed:
            act.set_choice(0, "tonemap", tm)
        changed, on = imgui.checkbox("turntable", state.turntable)
        if changed:
            act.set_turntable(on)
        imgui.same_line()
        imgui.set_next_item_width(120)
        changed, speed = imgui.slider_float("deg/s", state.turntable_speed, -90.0, 90.0, "%.0f")
        if changed:
            act.set_turntable(state.turntable, speed)
        if imgui.button("reset framing (F)"):
            act.reset_camera()
        scales = {"adaptive": None, "full": 1.0, "1/2": 0.5, "1/4": 0.25}
        current = next((k for k, v in scales.items() if v == state.interactive_scale), "adaptive")
        changed, label = combo(imgui, "interacting", current, scales,
                                "resolution of the lanes while a slider, the camera, the wipe or the turntable "
                                "moves; adaptive: as high as holds 30 fps (full resolution the frame after)")
        if changed:
            act.set_interactive_scale(scales[label])
        changed, samples = imgui.slider_int("still samples", state.still_samples, 1, STILL_SAMPLES_MAX)
        imgui.set_item_tooltip("jittered samples per pixel the view accumulates once nothing moves (box filter "
                               "one pixel wide; 1: none); any change restarts it")
        if changed:
            act.set_still_samples(samples)
        changed, mode = combo(imgui, "aa in motion", state.scene.aa_motion, AA_MOTION,
                               "the filter of a one-sample image (while moving, before accumulation): FXAA 3.11 "
                               "(Lottes 2009) on the display, or none")
        if changed:
            act.set_aa_motion(mode)
        imgui.separator()
        imgui.text(f"mesh: {scene.mesh}")
        changed, up = combo(imgui, "up axis", scene.up, UP_AXES,
                             "the mesh's up axis: y, or z for Blender / 3ds Max exports (glTF is y by its "
                             "specification); turned to the world's +Y and framed standing")
        if changed:
            act.set_up(up)
        imgui.set_next_item_width(-imgui.calc_text_size("load").x - 2 * imgui.get_style().frame_padding.x
                                  - imgui.get_style().item_spacing.x)
        if self.focus_field == "mesh file":
            imgui.set_keyboard_focus_here()
        changed, self.mesh_text = imgui.input_text("##mesh file", self.mesh_text)
        if self.focus_field == "mesh file" and imgui.is_item_active():
            self.focus_field = None
        imgui.set_item_tooltip("a mesh file path (or drop one on the window)")
        imgui.same_line()
        if imgui.button("load##mesh") and self.mesh_text:
            act.load_mesh(self.mesh_text)
        bundled = [p.stem for p in sorted((ASSET_DIR / "meshes").glob("*.ply"))]
        if bundled and imgui.begin_combo("bundled mesh", ""):
            for name in bundled:
                if imgui.selectable(name, False)[0]:
                    act.load_mesh(name)
            imgui.end_combo()
        imgui.text(f"environment: {scene.environment or 'none'}")
        imgui.set_next_item_width(-imgui.calc_text_size("load").x - 2 * imgui.get_style().frame_padding.x
                                  - imgui.get_style().item_spacing.x)
        changed, self.env_text = imgui.input_text("##environment file", self.env_text)
        imgui.set_item_tooltip("a environment file path (or drop one on the window)")
        imgui.same_line()
        if imgui.button("load##env") and self.env_text:
            act.load_environment(self.env_text)
        envs = ["none"] + [p.stem for p in sorted(HDRI_DIR.glob("*.exr"))]
        if imgui.begin_combo("bundled environment", ""):
            for name in envs:
                if imgui.selectable(name, False)[0]:
                    act.load_environment(name)
            imgui.end_combo()
        imgui.text_disabled("or drop a mesh, an environment or a preset on the window")

    def _files_panel(self) -> None:
        imgui, act = self.imgui, self.app.actions
        _, self.preset_text = imgui.input_text("preset", self.preset_text)
        imgui.set_item_tooltip("a name (saved under ~/.config/lookdev/presets) or a path ending in .toml")
        if imgui.button("save preset"):
            act.save_preset(self.preset_text)
        imgui.same_line()
        if imgui.button("load preset"):
            act.load_preset(self.preset_text)
        _, self.export_text = imgui.input_text("export", self.export_text)
        imgui.set_item_tooltip("the focused lane's material as .gltf (with the mesh), .mtlx (OpenPBR) or .usda; "
                               "textures beside it (docs/export.md)")
        if imgui.button("export material") and self.export_text:
            act.export_material(self.export_text)
        _, self.shot_text = imgui.input_text("screenshot", self.shot_text)
        imgui.set_item_tooltip("file name without extension (PNG + linear EXR); empty: lookdev-<time> here")
        if imgui.button("screenshot (F12)"):
            act.screenshot(self.shot_text or None)

    def _errors_panel(self) -> None:
        imgui, app = self.imgui, self.app
        text = app.shader_error_text()
        lane_errors = [(i, l.error) for i, l in enumerate(app.state.lanes) if l.error]
        if text or lane_errors:
            imgui.separator()
            imgui.text_colored((1.0, 0.4, 0.4, 1.0), "shader errors (the last good program keeps drawing):")
            imgui.push_text_wrap_pos(0.0)
            imgui.text_colored((1.0, 0.6, 0.6, 1.0), text or "\n".join(f"{chr(65 + i)}: {e}" for i, e in lane_errors))
            imgui.pop_text_wrap_pos()
        if imgui.button("reload shaders (R)"):
            app.actions.reload_shaders()
        messages = app.state.messages[-5:]
        if messages:
            imgui.separator()
            for m in messages:
                if m.level == "error":
                    imgui.push_text_wrap_pos(0.0)
                    imgui.text_colored((1.0, 0.45, 0.45, 1.0), m.text)
                    imgui.pop_text_wrap_pos()
                else:
                    imgui.text_wrapped(m.text)

    # -- view interaction and overlays ------------------------------------------------------------------
    @property
    def _view_dragging(self) -> bool:
        return getattr(self, "_orbiting", False)

    def _navigate(self, view) -> None:
        imgui, app = self.imgui, self.app
        io = imgui.get_io()
        state, act = app.state, app.actions
        self._orbiting = False
        if io.want_capture_mouse and not self.dragging_wipe:
            return
        mx, my = io.mouse_pos.x, io.mouse_pos.y
        if not view.contains(mx, my) and not (imgui.is_mouse_down(0) or imgui.is_mouse_down(1)):
            return
        wipe_x = view.x + state.wipe * view.w
        wipe_on = state.layout == "wipe" and len(state.lanes) > 1
        if wipe_on and imgui.is_mouse_clicked(0) and abs(mx - wipe_x) <= WIPE_GRAB_PX:
            self.dragging_wipe = True
        if self.dragging_wipe:
            if imgui.is_mouse_down(0):
                act.set_wipe((mx - view.x) / max(view.w, 1.0))
                return
            self.dragging_wipe = False
        d = io.mouse_delta
        if imgui.is_mouse_dragging(0) and (d.x or d.y):
            act.orbit(-0.3 * d.x, 0.3 * d.y)
            self._orbiting = True
        elif imgui.is_mouse_dragging(1) and d.x:
            act.rotate_environment(0.3 * d.x)
            self._orbiting = True
        elif imgui.is_mouse_down(0) or imgui.is_mouse_down(1):
            self._orbiting = True
        if io.mouse_wheel:
            act.zoom(0.9 ** io.mouse_wheel)
        if imgui.is_mouse_double_clicked(0):
            act.reset_camera()

    def _keys(self) -> None:
        """The shortcuts work whatever window was clicked last: only a text field being typed into takes
        the keyboard (imgui's want_capture_keyboard is also set by a merely focused panel)."""
        imgui, act = self.imgui, self.app.actions
        io = imgui.get_io()
        if io.want_text_input or io.key_ctrl or io.key_alt or io.key_super:
            return
        K = imgui.Key
        if imgui.is_key_pressed(K.f12, False) or imgui.is_key_pressed(K.p, False):
            act.screenshot()
        if imgui.is_key_pressed(K.f, False):
            act.reset_camera()
        if imgui.is_key_pressed(K.t, False):
            act.set_turntable(not self.app.state.turntable)
        if imgui.is_key_pressed(K.r, False):
            act.reload_shaders()
        if imgui.is_key_pressed(K.h, False):
            self.show_timers = not self.show_timers
        for n, key in enumerate((K._1, K._2, K._3, K._4)):
            if imgui.is_key_pressed(key, False) and n < len(self.app.state.lanes):
                act.focus(n)

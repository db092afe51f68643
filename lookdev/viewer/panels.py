"""The imgui interface. Widgets for parameters are generated from their declarations (lookdev/params.py):
a colour picker for a "color", a logarithmic slider when `log` is set, the range from `lo`/`hi`, the unit in
the format and the declaration's `doc` (with its range) as the tooltip. Structural choices are combos built
from their declarations (lookdev/models.py), shown where they apply. Every widget calls `ViewerActions`; nothing here touches the state directly.

Overlays drawn over the view: each lane's name and configuration, its error (a shader that does not
compile), the wipe line and the metrics.
"""

from __future__ import annotations

from typing import Any

from .. import ASSET_DIR, HDRI_DIR
from ..config import CONFIGS, USER_CHOICES, used_param_decls
from ..params import Param
from ..tonemap import TONEMAPPERS
from .lanes import grid_shape
from .state import BACKGROUND_MODES, LAYOUTS, LIGHTING_LOCKS, MAX_LANES
from .timers import METHODS

GROUP_ORDER = ("material", "coat", "light", "environment", "view")
GROUP_TITLES = {"material": "Material", "coat": "Coat (top layer)", "light": "Lights",
                "environment": "Environment", "view": "View"}
MESH_CHOICES = ("shaderball", "bunny", "teapot", "suzanne", "sphere")
WIPE_GRAB_PX = 6.0


def tooltip(decl: Param) -> str:
    scale = ", logarithmic" if decl.log else ""
    unit = f" {decl.unit}" if decl.unit else ""
    return f"{decl.doc}\nrange {decl.range_text()}{unit}{scale}"


def clamp_value(decl: Param, value: Any) -> Any:
    if decl.kind == "color":
        return tuple(min(max(float(v), decl.lo), decl.hi) for v in value)
    if decl.kind in ("float", "int"):
        v = min(max(float(value), decl.lo), decl.hi)
        return int(round(v)) if decl.kind == "int" else v
    return bool(value)


def param_widget(imgui, decl: Param, value: Any, label: str) -> tuple[bool, Any]:
    """One widget for one declaration; returns (changed, value clamped into the declared range)."""
    if decl.kind == "color":
        flags = imgui.ColorEditFlags_.float
        if decl.hi > 1.0:
            flags |= imgui.ColorEditFlags_.hdr
        changed, rgb = imgui.color_edit3(label, list(value), flags)
        new = tuple(rgb)
    elif decl.kind == "float":
        fmt = ("%.4g" if decl.log else "%.3f") + (f" {decl.unit}" if decl.unit else "")
        flags = imgui.SliderFlags_.logarithmic if decl.log else 0
        changed, new = imgui.slider_float(label, float(value), float(decl.lo), float(decl.hi), fmt, flags)
    elif decl.kind == "int":
        changed, new = imgui.slider_int(label, int(value), int(decl.lo), int(decl.hi))
    else:
        changed, new = imgui.checkbox(label, bool(value))
    imgui.set_item_tooltip(tooltip(decl))
    return changed, clamp_value(decl, new) if changed else value


def _combo(imgui, label: str, current: str, items, doc: str | None = None) -> tuple[bool, str]:
    items = list(items)
    index = items.index(current) if current in items else 0
    changed, index = imgui.combo(label, index, items)
    if doc:
        imgui.set_item_tooltip(doc)
    return changed, items[index]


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
        self.dragging_wipe = False
        self.show_timers = True
        self.expand_all = False        # tests: open every section so every widget is built
        self.show_demo = False

    # -- frame plumbing ---------------------------------------------------------------------------------
    def begin_frame(self) -> None:
        imgui = self.imgui
        imgui.backends.opengl3_new_frame()
        imgui.backends.glfw_new_frame()
        imgui.new_frame()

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
    def build(self, dt: float) -> None:
        imgui = self.imgui
        self._navigate()
        self._keys()
        imgui.set_next_window_pos((8, 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((360, 640), imgui.Cond_.first_use_ever)
        imgui.begin("lookdev")
        self._header()
        if self._section_header("Lanes", True):
            self._lanes_panel()
        if self._section_header("Configuration", True):
            self._config_panel()
        self._params_panel()
        if self._section_header("Scene and view"):
            self._scene_panel()
        if self._section_header("Presets and screenshots"):
            self._files_panel()
        self._errors_panel()
        imgui.end()
        if self.show_timers:
            self._timers_window()
        self._overlays()
        self.interacting = imgui.is_any_item_active() or self._view_dragging or self.dragging_wipe

    def _section_header(self, title: str, default_open: bool = False) -> bool:
        imgui = self.imgui
        if self.expand_all:
            imgui.set_next_item_open(True)
        return imgui.collapsing_header(title, imgui.TreeNodeFlags_.default_open if default_open else 0)

    def _header(self) -> None:
        imgui, app = self.imgui, self.app
        imgui.text_wrapped(app.renderer_name)
        interval = app.timers.interval.mean
        fps = f"{1000.0 / interval:.1f} fps" if interval else "-"
        drew = ", ".join(chr(65 + i) for i in app.last_frame_drew) or "nothing (unchanged)"
        imgui.text(f"{fps} (present interval)  drew: {drew}")
        if app.software:
            imgui.text_colored((1.0, 0.75, 0.3, 1.0), "software renderer: GPU timer queries untrustworthy")

    def _lanes_panel(self) -> None:
        imgui, state, act = self.imgui, self.app.state, self.app.actions
        for i, lane in enumerate(state.lanes):
            imgui.push_id(f"lane{i}")
            clicked, _ = imgui.selectable(lane.label(i), state.focus == i)
            if clicked:
                act.focus(i)
            imgui.set_item_tooltip(CONFIGS[lane.base][1])
            if len(state.lanes) > 1:
                imgui.same_line(imgui.get_window_width() - 30)
                if imgui.small_button("x"):
                    act.remove_lane(i)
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
        changed, layout = _combo(imgui, "layout", state.layout, LAYOUTS,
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
        imgui.text(f"lane {chr(65 + i)}")
        changed, base = _combo(imgui, "configuration", lane.base, CONFIGS, CONFIGS[lane.base][1])
        if changed:
            act.set_choice(i, "config", base)
        cfg = lane.cfg
        changed, layered = imgui.checkbox("layered", cfg.layered)
        if changed:
            act.set_choice(i, "layered", layered)
        for choice in USER_CHOICES:  # the combos of the choices that apply (lookdev/models.py)
            if choice.kind == "enum" and choice.applies(cfg):
                changed, value = _combo(imgui, choice.name, getattr(cfg, choice.name), choice.names, choice.doc)
                if changed:
                    act.set_choice(i, choice.name, value)
        if app.renderer.env is not None:
            changed, band = _combo(imgui, "sh_bands", str(cfg.sh_bands), ("2", "3", "4", "5"),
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
                imgui.pop_id()

    def _scene_panel(self) -> None:
        imgui, app = self.imgui, self.app
        state, act = app.state, app.actions
        scene = state.scene
        changed, mode = _combo(imgui, "background", state.background_mode, BACKGROUND_MODES,
                               "the environment behind the mesh: sharp, blurred (background_blur) or hidden")
        if changed:
            act.set_choice(0, "background", mode)
        changed, lock = _combo(imgui, "lighting", state.lighting, LIGHTING_LOCKS,
                               "lighting (environment and lights) fixed in the world, or turning with the "
                               "camera's orbit")
        if changed:
            act.set_choice(0, "lighting", lock)
        changed, tm = _combo(imgui, "tone mapper", scene.tonemap, TONEMAPPERS)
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
        scales = {"full": 1.0, "1/2": 0.5, "1/4": 0.25}
        current = next((k for k, v in scales.items() if v == state.interactive_scale), "full")
        changed, label = _combo(imgui, "while dragging", current, scales,
                                "resolution of the lanes while a slider or the camera is dragged")
        if changed:
            act.set_interactive_scale(scales[label])
        imgui.separator()
        imgui.text(f"mesh: {scene.mesh}")
        changed, self.mesh_text = imgui.input_text("mesh file", self.mesh_text)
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
        changed, self.env_text = imgui.input_text("environment file", self.env_text)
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
        _, self.shot_text = imgui.input_text("screenshot", self.shot_text)
        imgui.set_item_tooltip("file name without extension (PNG + linear EXR); empty: lookdev-<time> here")
        if imgui.button("screenshot (F12)"):
            act.screenshot(self.shot_text or None)

    def _errors_panel(self) -> None:
        imgui, app = self.imgui, self.app
        text = app.renderer.programs.error_text()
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

    def _timers_window(self) -> None:
        imgui, implot, app = self.imgui, self.implot, self.app
        timers, state = app.timers, app.state
        w, h = imgui.get_io().display_size
        imgui.set_next_window_pos((w - 428, 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((420, 360), imgui.Cond_.first_use_ever)
        imgui.begin("timers")
        method = timers.primary
        imgui.text_wrapped(f"method: {METHODS[method]}")
        if timers.query_warning:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_colored((1.0, 0.75, 0.3, 1.0), timers.query_warning)
            imgui.pop_text_wrap_pos()
        if method == "fenced":
            changed, every = imgui.slider_int("fence every N frames", max(timers.fence_every, 1), 1, 30)
            if changed:
                timers.fence_every = every
        table = timers.stats()
        if imgui.begin_table("sections", 4, imgui.TableFlags_.borders | imgui.TableFlags_.row_bg):
            for title in ("section", "mean ms", "min", "max"):
                imgui.table_setup_column(title)
            imgui.table_headers_row()
            for name in sorted(table):
                s = table[name]
                if s.mean is None:
                    continue
                imgui.table_next_row()
                for col, text in enumerate((name, f"{s.mean:.2f}", f"{s.min:.2f}", f"{s.max:.2f}")):
                    imgui.table_set_column_index(col)
                    imgui.text(text)
            imgui.end_table()
        iv = timers.interval
        if iv.mean is not None:
            imgui.text(f"present interval: mean {iv.mean:.1f} ms, min {iv.min:.1f}, max {iv.max:.1f} "
                       "(wall clock, includes idle waits)")
        if len(state.lanes) > 1:
            names = [f"frame/lane{i}" for i in range(len(state.lanes))]
            rel = timers.relative(names, f"frame/lane{state.baseline}")
            changed, base = imgui.combo("baseline", state.baseline,
                                        [chr(65 + i) for i in range(len(state.lanes))])
            if changed:
                app.actions.set_baseline(base)
            imgui.text("cost vs baseline: " + "  ".join(
                f"{chr(65 + i)} {rel[n]:.2f}x" if rel[n] is not None else f"{chr(65 + i)} -"
                for i, n in enumerate(names)))
        if implot.begin_plot("history (ms)", (-1, 150)):
            implot.setup_axes("sample", "ms", implot.AxisFlags_.auto_fit, implot.AxisFlags_.auto_fit)
            for name in ["frame"] + [n for n in sorted(table) if n.count("/") == 1 and n.startswith("frame/lane")]:
                s = table.get(name)
                if s is not None and len(s.samples) > 1:
                    implot.plot_line(name, s.history())
            implot.end_plot()
        imgui.end()

    # -- view interaction and overlays ------------------------------------------------------------------
    @property
    def _view_dragging(self) -> bool:
        return getattr(self, "_orbiting", False)

    def _navigate(self) -> None:
        imgui, app = self.imgui, self.app
        io = imgui.get_io()
        state, act = app.state, app.actions
        self._orbiting = False
        if io.want_capture_mouse and not self.dragging_wipe:
            return
        mx, my = io.mouse_pos.x, io.mouse_pos.y
        w = io.display_size.x
        wipe_x = state.wipe * w
        wipe_on = state.layout == "wipe" and len(state.lanes) > 1
        if wipe_on and imgui.is_mouse_clicked(0) and abs(mx - wipe_x) <= WIPE_GRAB_PX:
            self.dragging_wipe = True
        if self.dragging_wipe:
            if imgui.is_mouse_down(0):
                act.set_wipe(mx / max(w, 1.0))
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
        imgui, act = self.imgui, self.app.actions
        if imgui.get_io().want_capture_keyboard:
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

    def _overlays(self) -> None:
        imgui, app = self.imgui, self.app
        state = app.state
        draw = imgui.get_foreground_draw_list()
        io = imgui.get_io()
        w, h = io.display_size.x, io.display_size.y
        white = imgui.get_color_u32((1.0, 1.0, 1.0, 0.9))
        red = imgui.get_color_u32((1.0, 0.35, 0.35, 1.0))
        n = len(state.lanes)
        if n > 1 and state.layout == "wipe":
            a, b = state.wipe_lanes
            x = state.wipe * w
            draw.add_line((x, 0), (x, h), white, 2.0)
            draw.add_text((x - 120, h - 24), white, state.lanes[a].label(a)[:18])
            draw.add_text((x + 8, h - 24), white, state.lanes[b].label(b)[:18])
            cells = [(a, (0, 0, x, h)), (b, (x, 0, w - x, h))]
        elif n > 1:
            cols, rows = grid_shape(n)
            cw, ch = w / cols, h / rows
            cells = [(i, ((i % cols) * cw, (i // cols) * ch, cw, ch)) for i in range(n)]
            for i, (x, y, cw_, ch_) in cells:
                draw.add_rect((x, y), (x + cw_, y + ch_), imgui.get_color_u32((0, 0, 0, 0.6)), 0.0, 1.0)
                label = state.lanes[i].label(i)
                if state.layout == "difference" and i != state.reference:
                    label = f"|{chr(65 + i)} - {chr(65 + state.reference)}| x {state.diff_gain:g}"
                draw.add_text((x + 8, y + ch_ - 22), white, label)
        else:
            cells = [(0, (0, 0, w, h))]
        for i, (x, y, cw_, ch_) in cells:
            err = state.lanes[i].error
            if err:
                draw.add_text((x + 8, y + 8), red, _wrap(f"{chr(65 + i)}: {err}", max(20, int(cw_ / 7.5))))


def _wrap(text: str, width: int) -> str:
    out = []
    for line in text.splitlines()[:12]:
        while len(line) > width:
            out.append(line[:width])
            line = line[width:]
        out.append(line)
    return "\n".join(out)

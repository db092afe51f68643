"""The viewer's texture maps and mesh parts: a map file for any mapped parameter (the "map" button beside its
slider picks it), the map's gain slider, and the list of the mesh's parts, each shaded with its own material
(from the file) or overridden with the current one.

Actions validate like the command line (lookdev.maps.spec, lookdev.render.map_textures): a bad file or a parameter the
configuration does not read leaves the scene as it was and says why in the errors panel.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import LookdevError
from ..maps.spec import NORMAL, mappable_names, map_from_table


class MapActions:
    def __init__(self, app):
        self.app = app

    def set_map(self, name: str, path: str) -> bool:
        """Map `name` to the file `path` (relative to the working folder); the texture is loaded now."""
        state = self.app.state
        try:
            spec = map_from_table(name, {"file": path}, Path.cwd())
            self.app.renderer.maps.get(spec)
        except LookdevError as exc:
            state.notify(f"{name}: {exc}", "error")
            return False
        state.scene.maps[name] = spec
        state.notify(f"{name} from {Path(path).name}")
        return True

    def clear_map(self, name: str) -> None:
        self.app.state.scene.maps.pop(name, None)

    def set_gain(self, name: str, gain: float) -> bool:
        state = self.app.state
        try:
            spec = state.scene.maps[name].with_gain(gain)
            self.app.renderer.maps.get(spec)          # the range check of the remapped texels
        except LookdevError as exc:
            state.notify(f"{name}: {exc}", "error")
            return False
        state.scene.maps[name] = spec
        return True

    def override_part(self, index: int, on: bool) -> None:
        """Shade part `index` with the current material (on) or its own (off)."""
        overrides = self.app.state.scene.part_overrides
        (overrides.add if on else overrides.discard)(index)


class MapsPanel:
    """Drawn by lookdev.viewer.panels: `map_button` beside a slider, `draw` as its own section."""

    def __init__(self, app):
        self.app = app
        self.actions = MapActions(app)
        self.target = ""            # the parameter the file field maps
        self.path_text = ""

    def map_button(self, imgui, name: str) -> None:
        if name not in mappable_names():
            return
        imgui.same_line()
        mapped = name in self.app.state.scene.maps
        if imgui.small_button("map*" if mapped else "map"):
            self.target = name
        imgui.set_item_tooltip(f"{name} from a texture map (section 'Maps and parts')")

    def draw(self, imgui) -> None:
        scene = self.app.state.scene
        names = [n for n in mappable_names()]
        if self.target not in names:
            self.target = names[0]
        if imgui.begin_combo("parameter##map", self.target):
            for n in names:
                if imgui.selectable(n + (" (mapped)" if n in scene.maps else ""), n == self.target)[0]:
                    self.target = n
            imgui.end_combo()
        _, self.path_text = imgui.input_text("map file", self.path_text)
        imgui.same_line()
        if imgui.button("load##map") and self.path_text:
            self.actions.set_map(self.target, self.path_text)
        for name, spec in sorted(scene.maps.items()):
            imgui.push_id(f"map_{name}")
            imgui.text(f"{name}: {Path(spec.path).name}")
            imgui.same_line()
            if imgui.small_button("clear"):
                self.actions.clear_map(name)
            elif name != NORMAL:
                imgui.set_next_item_width(160)
                changed, gain = imgui.slider_float("gain", float(spec.gain), 0.0, 4.0, "%.3f")
                if changed:
                    self.actions.set_gain(name, gain)
            else:                               # the normal map's strength is the parameter normal_strength
                state = self.app.state
                decl = state.lanes[state.focus].params.decl("normal_strength")
                imgui.set_next_item_width(160)
                changed, value = imgui.slider_float("strength", float(state.lanes[state.focus].params[decl.name]),
                                                    decl.lo, decl.hi, "%.3f")
                imgui.set_item_tooltip(decl.doc)
                if changed:
                    self.app.actions.set_param(state.focus, decl.name, value)
            imgui.pop_id()
        mesh = self.app.renderer.mesh.mesh if self.app.renderer.mesh is not None else None
        parts = getattr(mesh, "parts", ())
        if len(parts) > 1 or any(p.material is not None for p in parts):
            imgui.separator()
            imgui.text("parts (ticked: shaded with the current material)")
            for index, part in enumerate(parts):
                own = part.material is not None
                label = f"{part.name}" + ("" if own else " (no material of its own)")
                changed, on = imgui.checkbox(f"{label}##part{index}", index in scene.part_overrides or not own)
                if changed and own:
                    self.actions.override_part(index, on)

"""Errors where the eye is: an overlay at the top of the 3D view listing what went wrong, until it is fixed or
dismissed.

* a shader that does not compile: its program, file:line and the compiler's message (the last good program
  keeps drawing); gone when a reload compiles;
* a failed load (mesh, environment, preset, a dropped file) or another error message: shown until dismissed
  or until newer messages push it out of the last few;
* non-finite pixels (NaN, Inf) counted on the GPU in a lane's last frame (lookdev/viewer/nonfinite.py), with the
  debug view that paints them magenta.

`problems()` is plain data (tests read it); `build()` draws it with imgui.
"""

from __future__ import annotations

from dataclasses import dataclass

RECENT_MESSAGES = 4       # an error message older than the last few messages has been superseded


@dataclass(frozen=True)
class Problem:
    key: str              # what a dismissal remembers
    kind: str             # "shader", "message" or "nonfinite"
    text: str


class ErrorOverlay:
    def __init__(self):
        self.dismissed: set[str] = set()

    def problems(self, app) -> list[Problem]:
        out = []
        shader = app.shader_error_text()
        if shader:
            out.append(Problem("shader:" + shader, "shader", "shader error (the last good program keeps "
                                                              "drawing):\n" + shader))
        for i, lane in enumerate(app.state.lanes):
            if lane.error and (not shader or lane.error not in shader):
                out.append(Problem(f"lane:{i}:{lane.error}", "shader", f"lane {chr(65 + i)}: {lane.error}"))
        for m in app.state.messages[-RECENT_MESSAGES:]:
            if m.level == "error" and "shader reload" not in m.text:
                out.append(Problem(f"message:{m.at}:{m.text}", "message", m.text))
        counts = app.compositor.nonfinite.counts
        for lane in sorted(counts):
            key = f"nonfinite:{lane}"
            if counts[lane].total:
                out.append(Problem(key, "nonfinite", f"lane {chr(65 + lane)}: {counts[lane].text()} in the "
                                                     "last frame"))
            else:
                self.dismissed.discard(key)       # a new occurrence shows again
        return [p for p in out if p.key not in self.dismissed]

    def dismiss(self, problems: list[Problem]) -> None:
        self.dismissed.update(p.key for p in problems)

    def build(self, imgui, app, view) -> None:
        problems = self.problems(app)
        if not problems:
            return
        imgui.set_next_window_pos((view.x + 8, view.y + 8), imgui.Cond_.always)
        imgui.set_next_window_size_constraints((min(320.0, view.w - 16.0), 0.0),
                                               (max(16.0, view.w - 16.0), max(40.0, view.h * 0.6)))
        imgui.set_next_window_bg_alpha(0.88)
        flags = (imgui.WindowFlags_.no_title_bar | imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize
                 | imgui.WindowFlags_.always_auto_resize | imgui.WindowFlags_.no_focus_on_appearing
                 | imgui.WindowFlags_.no_saved_settings)
        imgui.begin("errors on the view", None, flags)
        imgui.push_text_wrap_pos(view.w - 40.0)
        for p in problems:
            colour = (1.0, 0.75, 0.3, 1.0) if p.kind == "nonfinite" else (1.0, 0.45, 0.45, 1.0)
            imgui.text_colored(colour, p.text)
        imgui.pop_text_wrap_pos()
        if any(p.kind == "nonfinite" for p in problems):
            changed, on = imgui.checkbox("paint non-finite pixels magenta", app.renderer.mark_nonfinite)
            if changed:
                app.renderer.mark_nonfinite = on
        if imgui.button("dismiss"):
            self.dismiss(problems)
        imgui.end()

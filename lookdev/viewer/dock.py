"""The docked layout of the viewer window: a side column for the panel, a bottom strip for the timers, and the
3D view in the rest. The lanes tile the view and nothing of the interface is ever drawn over it (messages and
errors aside, which are overlays on purpose).

Rects are (x, y, w, h) in window pixels with a top-left origin, as imgui measures them; `Rect.gl_origin` gives
the bottom-left corner GL blits use. No GL and no imgui here.
"""

from __future__ import annotations

from dataclasses import dataclass

PANEL_WIDTH = 440          # the default: "background_blur", "fence every N frames" and the load buttons fit
PANEL_MIN, PANEL_MAX = 320, 900
TIMERS_HEIGHT = 230
VIEW_MIN = (160, 120)      # the view never shrinks below this: the docks give way first
DEFAULT_VIEW = (1280, 720)
SCREEN_MARGIN = (40, 80)   # room left on the screen for window decorations and a task bar


@dataclass(frozen=True)
class Rect:
    x: int
    y: int
    w: int
    h: int

    def contains(self, px: float, py: float) -> bool:
        return self.x <= px < self.x + self.w and self.y <= py < self.y + self.h

    def gl_origin(self, window_height: int) -> tuple[int, int]:
        """The bottom-left corner in GL window coordinates."""
        return (self.x, window_height - self.y - self.h)

    @property
    def size(self) -> tuple[int, int]:
        return (self.w, self.h)


@dataclass(frozen=True)
class DockLayout:
    window: tuple[int, int]
    panel: Rect | None
    timers: Rect | None
    view: Rect


def clamp_panel_width(width: float) -> int:
    return int(min(max(float(width), PANEL_MIN), PANEL_MAX))


def dock_layout(window: tuple[int, int], panel_width: int | None = PANEL_WIDTH,
                timers_height: int | None = TIMERS_HEIGHT) -> DockLayout:
    """Split the window: the panel on the left (None: no panel), the timers along the bottom of the rest
    (None: hidden), the view what remains. A window too small for both docks and `VIEW_MIN` shrinks the docks."""
    w, h = max(1, int(window[0])), max(1, int(window[1]))
    pw = 0 if panel_width is None else min(clamp_panel_width(panel_width), max(0, w - VIEW_MIN[0]))
    th = 0 if timers_height is None else min(int(timers_height), max(0, h - VIEW_MIN[1]))
    panel = Rect(0, 0, pw, h) if panel_width is not None and pw > 0 else None
    view = Rect(pw, 0, max(1, w - pw), max(1, h - th))
    timers = Rect(pw, h - th, max(1, w - pw), th) if timers_height is not None and th > 0 else None
    return DockLayout((w, h), panel, timers, view)


def window_size_for(view: tuple[int, int], screen: tuple[int, int] | None, panel_width: int = PANEL_WIDTH,
                    timers_height: int = TIMERS_HEIGHT) -> tuple[int, int]:
    """The window that holds a `view`-sized 3D view beside the docks, shrunk to fit the screen (its work area)
    when one is known: the view gives way, the docks keep their size."""
    w, h = int(view[0]) + panel_width, int(view[1]) + timers_height
    if screen is not None:
        w = min(w, max(panel_width + VIEW_MIN[0], int(screen[0]) - SCREEN_MARGIN[0]))
        h = min(h, max(timers_height + VIEW_MIN[1], int(screen[1]) - SCREEN_MARGIN[1]))
    return w, h

"""The interactive viewer (`lookdev view`): a glfw window and an imgui interface over the shared renderer.

Modules: `app` (the window, the frame loop), `actions` (the controller every click goes through), `state`
(lanes, links, layout), `panels` (imgui, generated from the parameter declarations), `lanes` (grid, wipe,
difference heat map and metrics), `timers` (GPU queries read late, fenced wall clock), `hotreload` (shaders/
polling and the reloading program cache).
"""

from __future__ import annotations


def __getattr__(name):
    if name in ("ViewerApp", "run_viewer"):
        from . import app

        return getattr(app, name)
    raise AttributeError(name)

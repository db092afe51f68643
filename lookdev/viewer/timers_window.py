"""The timers dock of the viewer (lookdev/viewer/timers.py measures; this draws): the timing method, a table
of each section's milliseconds, the present interval, the lanes' cost against a baseline lane, and the history
plot."""

from __future__ import annotations

from .timers import METHODS


def timers_window(imgui, implot, app, rect) -> None:
    """The timers dock: the method, each section's mean/min/max, the present interval, each lane's cost
    against the baseline lane and the history plot."""
    timers, state = app.timers, app.state
    imgui.set_next_window_pos((rect.x, rect.y), imgui.Cond_.always)
    imgui.set_next_window_size((rect.w, rect.h), imgui.Cond_.always)
    flags = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | imgui.WindowFlags_.no_collapse
             | imgui.WindowFlags_.no_title_bar)
    imgui.set_next_window_bg_alpha(1.0)
    imgui.begin("timers", None, flags)
    imgui.begin_child("timer figures", (rect.w * 0.5, 0))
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
    imgui.end_child()
    imgui.same_line()
    if implot.begin_plot("history (ms)", (-1, -1)):
        implot.setup_axes("sample", "ms", implot.AxisFlags_.auto_fit, implot.AxisFlags_.auto_fit)
        for name in ["frame"] + [n for n in sorted(table) if n.count("/") == 1 and n.startswith("frame/lane")]:
            s = table.get(name)
            if s is not None and len(s.samples) > 1:
                implot.plot_line(name, s.history())
        implot.end_plot()
    imgui.end()

"""The timers dock of the viewer (lookdev/viewer/timers.py measures; this draws), in three columns that each fit
the strip: the method and the present interval with the lanes' cost against a baseline lane; each section's
milliseconds (a table that scrolls under its frozen header, its name column as wide as its longest name); the
history plot. The long texts (what a method measures, why a software renderer's queries are not shown) are
tooltips of their one-line summaries."""

from __future__ import annotations

from .timers import METHODS

METHOD_NAMES = {"gpu-query": "GPU timestamp queries", "fenced": "finish-fenced wall clock"}
TABLE_MAX_SHARE = 0.65        # of the strip's usable width, at most, for the table
TEXT_MIN, PLOT_MIN = 170.0, 120.0   # pixels: the text column's least width; a plot narrower is not drawn
WIDEST_FIGURE = "999.99"      # milliseconds the figure columns are sized for


def section_rows(names) -> list[tuple[str, str]]:
    """(section, shown name) in tree order: a nested section is shown as its last part, indented by its depth
    (`frame/lane0/surface` -> `    surface` under `  lane0` under `frame`), so the name column stays narrow."""
    return [(name, "  " * name.count("/") + name.rsplit("/", 1)[-1]) for name in sorted(names)]


def column_widths(width: float, spacing: float, table_needs: float) -> tuple[float, float, float]:
    """(text, table, plot) widths in a strip `width` wide: the table as wide as its columns' text needs
    (`table_needs`), up to TABLE_MAX_SHARE; the text half of the rest, at least TEXT_MIN; the plot what is left,
    or 0 (not drawn) where that is under PLOT_MIN."""
    usable = max(0.0, width - 2.0 * spacing)
    table = min(table_needs, usable * TABLE_MAX_SHARE)
    rest = usable - table
    text = min(rest, max(TEXT_MIN, 0.5 * rest))
    plot = rest - text
    if plot < PLOT_MIN:
        text, plot = rest + spacing, 0.0
    return text, table, plot


def table_width(name_px: float, figure_px: float, cell_padding: float, scrollbar: float) -> float:
    """The width of the sections table whose name column holds `name_px` and each of its three figure columns
    `figure_px` of text, with its cell padding, borders and vertical scrollbar."""
    return name_px + 3.0 * figure_px + 4.0 * (2.0 * cell_padding + 1.0) + scrollbar + 2.0


def timers_window(imgui, implot, app, rect) -> dict:
    """The timers dock. Returns what it measured of its fit (tests read it): `text_overflow_px`, how far the
    text column's content passes its box (0: nothing cut); `table_short_px`, how much narrower the table is
    than its columns' text; `name_column_px` and `widest_name_px`, the name column against its widest name."""
    timers, state = app.timers, app.state
    imgui.set_next_window_pos((rect.x, rect.y), imgui.Cond_.always)
    imgui.set_next_window_size((rect.w, rect.h), imgui.Cond_.always)
    flags = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | imgui.WindowFlags_.no_collapse
             | imgui.WindowFlags_.no_title_bar)
    imgui.set_next_window_bg_alpha(1.0)
    imgui.begin("timers", None, flags)
    fit = {}
    method = timers.primary
    table = timers.stats()
    style = imgui.get_style()
    rows = [(name, shown) for name, shown in section_rows(table) if table[name].mean is not None]
    widest = max([imgui.calc_text_size(shown).x for _, shown in rows] + [imgui.calc_text_size("section").x])
    figure = max(imgui.calc_text_size(t).x for t in (WIDEST_FIGURE, "mean"))
    needs = table_width(widest, figure, style.cell_padding.x, style.scrollbar_size)
    text_w, table_w, plot_w = column_widths(imgui.get_content_region_avail().x, style.item_spacing.x, needs)
    fit["table_short_px"] = max(0.0, needs - table_w)

    imgui.begin_child("timer text", (text_w, 0))
    imgui.push_text_wrap_pos(0.0)
    imgui.text_wrapped(f"method: {METHOD_NAMES[method]}")
    imgui.set_item_tooltip(METHODS[method])
    if timers.query_warning:
        imgui.text_colored((1.0, 0.75, 0.3, 1.0), "GPU queries untrusted here (hover)")
        imgui.set_item_tooltip(timers.query_warning)
    if method == "fenced":
        imgui.set_next_item_width(max(40.0, text_w - imgui.calc_text_size("fence every").x
                                      - 3.0 * imgui.get_style().item_spacing.x))
        changed, every = imgui.slider_int("fence every", max(timers.fence_every, 1), 1, 30)
        imgui.set_item_tooltip("fence one frame in N (glFinish around each section of that frame)")
        if changed:
            timers.fence_every = every
    iv = timers.interval
    if iv.mean is not None:
        imgui.text_wrapped(f"present interval: {iv.mean:.1f} ms (min {iv.min:.1f}, max {iv.max:.1f})")
        imgui.set_item_tooltip(METHODS["interval"] + "; includes the idle loop's waits")
    if len(state.lanes) > 1:
        names = [f"frame/lane{i}" for i in range(len(state.lanes))]
        rel = timers.relative(names, f"frame/lane{state.baseline}")
        imgui.set_next_item_width(max(40.0, text_w - imgui.calc_text_size("baseline").x
                                      - 3.0 * imgui.get_style().item_spacing.x))
        changed, base = imgui.combo("baseline", state.baseline, [chr(65 + i) for i in range(len(state.lanes))])
        if changed:
            app.actions.set_baseline(base)
        imgui.text_wrapped("cost vs baseline: " + "  ".join(
            f"{chr(65 + i)} {rel[n]:.2f}x" if rel[n] is not None else f"{chr(65 + i)} -"
            for i, n in enumerate(names)))
    imgui.pop_text_wrap_pos()
    fit["text_overflow_px"] = imgui.get_scroll_max_y() + imgui.get_scroll_max_x()
    imgui.end_child()

    imgui.same_line()
    imgui.begin_child("timer table", (table_w, 0))
    table_flags = (imgui.TableFlags_.borders | imgui.TableFlags_.row_bg | imgui.TableFlags_.scroll_y
                   | imgui.TableFlags_.sizing_fixed_fit)
    if imgui.begin_table("sections", 4, table_flags):
        imgui.table_setup_scroll_freeze(0, 1)
        imgui.table_setup_column("section", imgui.TableColumnFlags_.width_fixed, widest)
        for title in ("mean", "min", "max"):
            imgui.table_setup_column(title, imgui.TableColumnFlags_.width_fixed, figure)
        imgui.table_headers_row()
        for name, shown in rows:
            s = table[name]
            imgui.table_next_row()
            for col, text in enumerate((shown, f"{s.mean:.2f}", f"{s.min:.2f}", f"{s.max:.2f}")):
                imgui.table_set_column_index(col)
                imgui.text(text)
                if col == 0:
                    imgui.set_item_tooltip(name)
        imgui.table_set_column_index(0)
        fit["name_column_px"] = imgui.get_content_region_avail().x
        imgui.end_table()
    fit["widest_name_px"] = widest
    imgui.end_child()

    if plot_w > 0.0:
        imgui.same_line()
        _plot(implot, table, state)
    imgui.end()
    return fit


def _plot(implot, table, state) -> None:
    if implot.begin_plot("history (ms)", (-1, -1)):
        implot.setup_axes("sample", "ms", implot.AxisFlags_.auto_fit, implot.AxisFlags_.auto_fit)
        lanes = [(f"frame/lane{i}", chr(65 + i)) for i in range(len(state.lanes))]
        for name, label in [("frame", "frame")] + lanes:      # short labels: the legend fits a narrow plot
            s = table.get(name)
            if s is not None and len(s.samples) > 1:
                implot.plot_line(label, s.history())
        implot.end_plot()

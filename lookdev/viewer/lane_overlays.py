"""What the viewer draws over each lane of the 3D view (clipped to it): the lane's name and configuration, a
reference lane's sample count and noise, a real-time lane's accumulated samples per pixel (bottom right), the wipe line and the lane's draw error."""

from __future__ import annotations

from .lanes import placements


def lane_overlays(imgui, app, view) -> None:
    """Over the view, each inside its own lane (clipped to it): the lane's name and configuration, the
    wipe line, the lane's draw error."""
    state = app.state
    draw = imgui.get_background_draw_list()
    white = imgui.get_color_u32((1.0, 1.0, 1.0, 0.9))
    shadow = imgui.get_color_u32((0.0, 0.0, 0.0, 0.75))
    red = imgui.get_color_u32((1.0, 0.35, 0.35, 1.0))
    n = len(state.lanes)
    cells = lane_cells(state, view)
    if n > 1 and state.layout == "wipe":
        x = view.x + state.wipe * view.w
        draw.add_line((x, view.y), (x, view.y + view.h), white, 2.0)
    for i, (x, y, cw, ch) in cells:
        draw.push_clip_rect((x, y), (x + cw, y + ch), True)
        reference = app.compositor.references.get(i) if state.lanes[i].mode == "reference" else None
        if n > 1 or reference is not None:
            if state.layout != "wipe" and n > 1:
                draw.add_rect((x, y), (x + cw, y + ch), shadow, 0.0, 1.0)
            label = state.lanes[i].label(i)
            if state.layout == "difference" and i != state.reference and n > 1:
                label = f"|{chr(65 + i)} - {chr(65 + state.reference)}| x {state.diff_gain:g}"
            if reference is not None:
                label += "\n" + reference.status()
            tx = x + 8 if state.layout != "wipe" or i == state.wipe_lanes[0] else x + 10
            dy = 22 + 16 * label.count("\n")
            draw.add_text((tx + 1, y + ch - dy + 1), shadow, label)
            draw.add_text((tx, y + ch - dy), white, label)
        shown = app.compositor.shown.get(i, 0)
        if reference is None and state.still_samples > 1 and shown > 0:
            text = f"{shown}/{state.still_samples} samples"
            w = imgui.calc_text_size(text).x
            draw.add_text((x + cw - w - 7, y + ch - 21), shadow, text)
            draw.add_text((x + cw - w - 8, y + ch - 22), white, text)
        err = state.lanes[i].error
        if err:
            draw.add_text((x + 8, y + 8), red, _wrap(f"{chr(65 + i)}: {err}", max(20, int(cw / 7.5))))
        draw.pop_clip_rect()


def lane_cells(state, view) -> list[tuple[int, tuple[float, float, float, float]]]:
    """(lane, (x, y, w, h)) of each lane's visible part, window pixels with a top-left origin: the same split
    as the compositor's placements."""
    out = []
    for p in placements(state.layout, len(state.lanes), view.size, state.wipe, state.wipe_lanes):
        x, y, w, h = p.rect()
        out.append((p.lane, (view.x + x, view.y + view.h - y - h, w, h)))
    return out


def _wrap(text: str, width: int) -> str:
    out = []
    for line in text.splitlines()[:12]:
        while len(line) > width:
            out.append(line[:width])
            line = line[width:]
        out.append(line)
    return "\n".join(out)

"""Labels for contact sheets, so that a wedge reads without its command line: a title line naming the scene,
the column axis's values across the top, the row axis's values down the left. Text is drawn with Pillow's
bundled FreeType font (`ImageFont.load_default(size)`); the tiles themselves are pasted untouched, so each
tile's pixels are the renderer's.

`label_sheet` returns the labelled image and where the bare grid sits inside it (its top-left corner), which
`lookdev sheet` records in the image metadata.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

BACKGROUND = (28, 28, 30)
TEXT = (225, 225, 225)
TITLE = (255, 255, 255)
PAD = 6


def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def format_value(value) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (tuple, list)):
        return ", ".join(format_value(v) for v in value)
    return str(value)


def step_text(key: str, value) -> str:
    """The label of one step: `shininess = 64`, a configuration's name, `yaw 90°`."""
    if key == "config":
        return str(value)
    if key == "camera.yaw":
        return f"yaw {float(value):.4g}°"
    if key == "env_rotation":
        return f"env_rotation {float(value):.4g}°"
    return f"{key} = {format_value(value)}"


def scene_title(scene, varied: set[str] = frozenset()) -> str:
    """The title line: mesh, environment, configuration (unless an axis varies it), tone mapper, tile size."""
    env = scene.environment or "none"
    mesh = Path(str(scene.mesh)).stem if scene.mesh else "none"
    env = Path(str(env)).stem if env != "none" else env
    parts = [f"{mesh} under {env}"] + ([] if "config" in varied else [scene.config.text])
    samples = getattr(scene, "samples", 1)
    size = f"tiles {scene.width}x{scene.height}" + (f", {samples} samples" if samples > 1 else "")
    return "  |  ".join(parts + [scene.tonemap, size])


def _fit(draw, text: str, font, width: int) -> str:
    """`text`, shortened with an ellipsis to fit `width` pixels."""
    if width <= 0 or draw.textlength(text, font=font) <= width:
        return text
    while text and draw.textlength(text + "…", font=font) > width:
        text = text[:-1]
    return text + "…"


def label_sheet(grid: np.ndarray, tile: tuple[int, int], rows: list[str], columns: list[str] | None,
                title: str, font_size: int | None = None) -> tuple[np.ndarray, tuple[int, int]]:
    """Frame the (H, W, 3) uint8 `grid` of tiles of `tile` = (w, h) pixels with a title, the column labels
    (None: a single column, no labels across) and the row labels. Returns (image, grid's top-left corner)."""
    from PIL import Image, ImageDraw

    tw, th = tile
    size = font_size or int(min(max(11, th // 8), 18))
    font = _font(size)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    line = size + 2 * PAD
    row_w = min(int(max(probe.textlength(t, font=font) for t in rows)) + 2 * PAD, max(4 * tw, 240))
    top = line + (line if columns else 0)
    gh, gw = grid.shape[:2]
    width = max(row_w + gw, int(probe.textlength(title, font=font)) + 2 * PAD)
    height = top + gh
    image = Image.new("RGB", (width, height), BACKGROUND)
    image.paste(Image.fromarray(np.ascontiguousarray(grid)), (row_w, top))
    draw = ImageDraw.Draw(image)
    draw.text((PAD, PAD), _fit(draw, title, font, width - 2 * PAD), fill=TITLE, font=font)
    if columns:
        for j, text in enumerate(columns):
            x = row_w + j * tw
            text = _fit(draw, text, font, tw - 2 * PAD)
            draw.text((x + (tw - draw.textlength(text, font=font)) / 2, line + PAD), text, fill=TEXT, font=font)
    for i, text in enumerate(rows):
        y = top + i * th + (th - size) / 2
        draw.text((PAD, y), _fit(draw, text, font, row_w - 2 * PAD), fill=TEXT, font=font)
    return np.asarray(image, np.uint8), (row_w, top)

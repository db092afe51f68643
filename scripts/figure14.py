"""Render the README's Figure 14 (docs/images/figure14.png): the four configurations of the paper's Figure 14 on
the shader ball under courtyard.exr, 400x300 tiles in a 2x2 grid. Run: .venv/bin/python scripts/figure14.py"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lookdev.cli import main  # noqa: E402
from lookdev.io.images import read_image, write_png_atomic  # noqa: E402

TILES = [
    ["--config", "bp-lambert"],
    ["--config", "bp-oren-nayar", "--set", "shininess=8"],
    ["--config", "layered-bp-lambert", "--preset", "lacquer"],
    ["--config", "layered-bp-oren-nayar", "--preset", "skin"],
]
DESCRIPTION = ("bp-lambert | bp-oren-nayar (s=8) / layered-bp-lambert lacquer | layered-bp-oren-nayar skin, "
               "courtyard.exr")


def run() -> Path:
    images = []
    with tempfile.TemporaryDirectory() as folder:
        for i, args in enumerate(TILES):
            out = Path(folder) / f"tile{i}.png"
            if main(["render", "--env", "courtyard", "--size", "400x300", *args, "--out", str(out)]) != 0:
                raise SystemExit(f"render {' '.join(args)} failed")
            images.append((read_image(out)[0] * 255.0 + 0.5).astype(np.uint8))
    grid = np.concatenate([np.concatenate(images[:2], axis=1), np.concatenate(images[2:], axis=1)], axis=0)
    return write_png_atomic(ROOT / "docs" / "images" / "figure14.png", grid, {"Description": DESCRIPTION})


if __name__ == "__main__":
    print(f"wrote {run()}")

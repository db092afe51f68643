"""The viewer before and after its still-view accumulation (docs/images/aa_viewer.png): the 3D view of a real
window at one sample and once it has converged to 16, with a 4x enlarged crop of the shader ball's rings below
each. Needs a display: xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python scripts/aa_screenshots.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SIZE = (640, 360)
CROP = (slice(120, 200), slice(250, 410))     # rows, columns of the view: the rings' edges


def main() -> int:
    from lookdev.io.images import write_png_atomic
    from lookdev.scene.scene import Scene
    from lookdev.viewer.app import ViewerApp

    scene = Scene(width=SIZE[0], height=SIZE[1])
    shots = []
    with ViewerApp(scene, size=SIZE, vsync=False, strict=True, ui=False, warm_up=False) as app:
        app.frame(capture_window=True)
        shots.append((app.compositor.shown[0], app.window_image.copy()))
        while app.last_frame_drew:
            app.frame(capture_window=True)
        shots.append((app.compositor.shown[0], app.window_image.copy()))
    columns = []
    for samples, image in shots:
        crop = np.repeat(np.repeat(image[CROP], 4, axis=0), 4, axis=1)      # 640 wide, as the view
        columns.append(np.concatenate([image, crop], axis=0))
        print(f"{samples} samples", file=sys.stderr)
    out = np.concatenate([columns[0], np.full((columns[0].shape[0], 8, 3), 255, np.uint8), columns[1]], axis=1)
    write_png_atomic(ROOT / "docs" / "images" / "aa_viewer.png", np.ascontiguousarray(out),
                     {"lookdev:source": "scripts/aa_screenshots.py: the viewer at 1 sample (left) and 16 (right)"})
    return 0


if __name__ == "__main__":
    sys.exit(main())

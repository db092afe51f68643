"""The Blinn-Phong to GGX roughness of the export (lookdev/interchange/bp_ggx_fit.py) against Walter's width match
r = (2/(s + 2))^(1/4), in images: a bp-lambert material of shininess s rendered by lookdev beside the GGX
material of each roughness (lookdev's own GGX lobe), under the studio environment and under one directional
light, RMSE / PSNR / mean FLIP of the 8-bit renders (lookdev/testing/compare.py). The fit minimises the projected
lobes' L2 difference over view angles; this says how that measure and the images agree.
Run: PYTHONPATH=. .venv/bin/python benchmarks/bench_export_fit.py [--size 256x192]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lookdev.interchange.bp_ggx_fit import roughness_of_shininess, walter_roughness  # noqa: E402
from lookdev.report.export_error import compare_scenes  # noqa: E402
from lookdev.scene.scene import Light, Scene, parse_size  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--size", default="256x192")
    size = parse_size(p.parse_args().size)
    print("| shininess | lighting | fitted r | RMSE / PSNR / FLIP (fit) | Walter r | RMSE / PSNR / FLIP (Walter) |")
    print("|---|---|---|---|---|---|")
    for s in (8.0, 64.0, 1000.0):
        for lighting in ("studio", "one light"):
            cells = []
            for r in (float(roughness_of_shininess(s)), float(walter_roughness(s))):
                scenes = [Scene(config="bp-lambert"), Scene(config="bp-lambert:specular=ggx")]
                scenes[0].params.set("shininess", s)
                scenes[1].params.set("roughness", r)
                for scene in scenes:
                    scene.width, scene.height = size
                    if lighting == "one light":
                        scene.environment = None
                        scene.set_lights([Light((1.0, 1.0, 1.0))])
                m = compare_scenes(*scenes).metrics
                cells += [f"{r:.4f}", f"{m['rmse']:.4f} / {m['psnr']:.1f} / {m['flip_mean']:.4f}"]
            print(f"| {s:g} | {lighting} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The export's error: the exported file read back (readback.py: the target's own semantics, through the
mapping's inverse) and rendered by lookdev's own models beside the original material, compared with RMSE, PSNR
and FLIP (lookdev/testing/compare.py, LDR: the tone-mapped PNGs). lookdev renders the read-back material with its
GGX lobe (single layer), its EON or qualitative Oren-Nayar diffuse and its Blinn-Phong coat and bottom (layered:
its only coat), so the error measures what the format loses of the material *as lookdev shades it*:

* single layer, Blinn-Phong configurations: the Eq 1 lobe against its fitted GGX lobe;
* Oren-Nayar variants other than the target's diffuse model, and any roughness for Lambertian targets
  (glTF, UsdPreviewSurface);
* layered: what the target drops or folds (glTF's fixed coat index 1.5 and its missing coat colour,
  UsdPreviewSurface's missing specular weight); the Blinn-Phong to GGX fit of the coat and bottom lobes is
  inverted on the way back (lookdev has no GGX coat), so it is not in this number: the single-layer rows show
  that fit's size.

`lookdev export --measure` prints the numbers for one export; `python -m lookdev.report.export_error`
writes the table of every bundled preset and every configuration against every target (docs/export.md).
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

TARGETS = (("gltf", "openpbr"), ("mtlx", "openpbr"), ("mtlx", "standard_surface"), ("usda", "usd_preview_surface"))
TARGET_LABELS = {("gltf", "openpbr"): "glTF", ("mtlx", "openpbr"): "OpenPBR", ("mtlx", "standard_surface"):
                 "Standard Surface", ("usda", "usd_preview_surface"): "UsdPreviewSurface"}


def _quiet(_msg: str) -> None:
    pass


def read_back_scene(scene, material: Path):
    """The scene with its material replaced by the one read from `material` (notes returned, not printed)."""
    from ..interchange.readback import apply_material

    back = replace(scene, params=scene.params.copy(), maps=dict(scene.maps))
    back.config = scene.config.text
    notes = apply_material(back, Path(material), log=_quiet)
    return back, notes


class Renders:
    """One headless renderer for many scenes of one mesh and environment (lookdev.render.headless's steps, kept loaded:
    the table renders dozens of materials on the same scene)."""

    def __init__(self):
        from ..render.context import headless_context
        from ..render.renderer import Renderer

        self.ctx = headless_context()
        self.renderer = Renderer(self.ctx)
        self.loaded = None

    def image(self, scene):
        """The scene's display pixels as float RGB in [0, 1] (what `lookdev render` writes to a PNG)."""
        import numpy as np

        from ..render.headless import check_image, load_scene_assets
        from ..render.offscreen import Offscreen

        key = (str(scene.mesh_path()), str(scene.environment_path()), scene.up)
        if key != self.loaded:
            load_scene_assets(self.renderer, scene)
            self.loaded = key
        target = Offscreen(self.ctx, (scene.width, scene.height))
        try:
            rgb = target.frame(self.renderer, scene, scene.shader_config())
        finally:
            target.release()
        check_image(rgb.astype(np.float32), rgb)
        return rgb.astype(np.float32) / np.float32(255.0)


_RENDERS: list = []


def renders() -> Renders:
    if not _RENDERS:
        _RENDERS.append(Renders())
    return _RENDERS[0]


def compare_scenes(original, back, reference=None):
    """The lookdev.testing.compare Comparison of the read-back scene's render against the original's (LDR, as the
    PNGs `lookdev render` writes); `reference` is the original's image when already rendered."""
    from ..testing.compare import compare_arrays

    r = renders()
    ref = r.image(original) if reference is None else reference
    return compare_arrays(ref, r.image(back), hdr=False)


def measure_file(scene, material: Path):
    """The error of an exported file against the scene it came from."""
    with tempfile.TemporaryDirectory(prefix="lookdev-export-") as folder:
        back, notes = read_back_scene(scene, material)
        del folder
        return compare_scenes(scene, back), notes


def measure(scene, fmt: str, model: str, folder: Path, reference=None):
    """Export the scene's material into `folder`, read it back, render both: (Comparison, export notes);
    `reference`: the original's image when already rendered."""
    from ..interchange.export import FORMATS, plan, write

    out = Path(folder) / f"material{FORMATS[fmt]}"
    export = plan(scene, fmt, out, model)
    write(export, {})
    back, _ = read_back_scene(scene, out)
    return compare_scenes(scene, back, reference), export.notes


def metrics_text(comparison) -> str:
    m = comparison.metrics
    return f"RMSE {m['rmse']:.4f}, PSNR {m['psnr']:.2f} dB, FLIP mean {m['flip_mean']:.4f}"


# -- the table --------------------------------------------------------------------------------------------------
def cases():
    """(label, scene) of every bundled preset and every configuration (default values), on the bundled scene."""
    from ..registry.config import CONFIGS
    from ..scene.presets import PRESET_DIR, load_preset
    from ..scene.scene import Scene

    out = []
    for path in sorted(PRESET_DIR.glob("*.toml")):
        out.append((f"preset {path.stem}", load_preset(str(path), Scene())))
    for name in CONFIGS:
        out.append((f"config {name}", Scene(config=name)))
    return out


def table(size=(256, 192), progress=None) -> list[dict]:
    rows = []
    for label, scene in cases():
        scene.width, scene.height = size
        row = {"case": label, "config": scene.config.text, "targets": {}}
        reference = renders().image(scene)
        for fmt, model in TARGETS:
            with tempfile.TemporaryDirectory(prefix="lookdev-export-") as folder:   # fresh paths: no stale maps
                comparison, _ = measure(scene, fmt, model, Path(folder), reference)
            row["targets"][TARGET_LABELS[(fmt, model)]] = {k: comparison.metrics[k] for k in
                                                           ("rmse", "psnr", "flip_mean")}
            if progress:
                progress(f"{label} -> {TARGET_LABELS[(fmt, model)]}: {metrics_text(comparison)}")
        rows.append(row)
    return rows


def markdown(rows: list[dict], size, seconds: float, renderer: str) -> str:
    labels = [TARGET_LABELS[t] for t in TARGETS]
    lines = [f"Export error, {size[0]}x{size[1]} PNG renders of the bundled default scene (shaderball, studio "
             f"environment), {renderer}; `python -m lookdev.report.export_error` ({seconds:.0f} s). Each "
             "cell: RMSE / PSNR dB / mean FLIP of the read-back render against the original.", "",
             "| case | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for row in rows:
        cells = []
        for label in labels:
            m = row["targets"][label]
            psnr = "inf" if m["psnr"] == float("inf") else f"{m['psnr']:.1f}"
            cells.append(f"{m['rmse']:.4f} / {psnr} / {m['flip_mean']:.4f}")
        lines.append(f"| {row['case']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    import argparse

    from ..render.context import headless_context, renderer_string

    p = argparse.ArgumentParser(prog="python -m lookdev.report.export_error", description=__doc__.split("\n")[0])
    p.add_argument("--size", default="256x192")
    p.add_argument("--out", help="write the Markdown table to this file (else stdout)")
    args = p.parse_args(argv)
    from ..scene.scene import parse_size

    size = parse_size(args.size)
    t0 = time.perf_counter()
    rows = table(size, progress=lambda msg: print(msg, file=sys.stderr))
    text = markdown(rows, size, time.perf_counter() - t0, renderer_string(headless_context()))
    if args.out:
        from ..io.atomic import write_text_atomic

        write_text_atomic(Path(args.out), text)
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

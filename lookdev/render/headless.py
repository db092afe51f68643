"""The headless front door: an EGL context, the shared renderer, an offscreen framebuffer, an image on disk."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..registry.config import check_environment_choices
from ..errors import LookdevError
from .context import headless_context, renderer_string
from .offscreen import Offscreen
from .renderer import Renderer
from ..scene.scene import Scene

OUTPUT_EXTS = (".png", ".exr")


@dataclass
class RenderResult:
    path: Path
    size: tuple[int, int]
    renderer: str
    config: str
    timings_ms: dict[str, float]
    load_ms: dict[str, float]


def check_output_path(path: Path) -> None:
    """Refuse an output before any work is done: wrong extension or a folder that does not exist."""
    if path.suffix.lower() not in OUTPUT_EXTS:
        raise LookdevError(f"output '{path}' must end in {' or '.join(OUTPUT_EXTS)} "
                           "(.png: tone-mapped sRGB, .exr: linear float)")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise LookdevError(f"output folder '{parent}' does not exist")
    if path.is_dir():
        raise LookdevError(f"output '{path}' is a folder")


def load_scene_assets(renderer: Renderer, scene: Scene, log=None) -> dict[str, float]:
    """Load the scene's mesh and environment into `renderer`; return load times in ms."""
    from ..environment.image import load_environment
    from ..mesh.load import load_mesh
    from ..mesh.upaxis import oriented

    times = {}
    t0 = time.perf_counter()
    mesh = oriented(load_mesh(scene.mesh_path()), scene.up)
    times["mesh"] = (time.perf_counter() - t0) * 1e3
    renderer.set_mesh(mesh)
    if log:
        from ..mesh.parts import mesh_notes

        for note in mesh_notes(mesh, scene.mesh_materials):
            log(f"note: {note}")
    env_path = scene.environment_path()
    if env_path is not None:
        t0 = time.perf_counter()
        env = load_environment(env_path)
        times["environment"] = (time.perf_counter() - t0) * 1e3
        if log and env.reduction_note():
            log(env.reduction_note())
        if log and any(env.fixed.values()):
            log(env.summary())
        renderer.set_environment(env)
    else:
        renderer.set_environment(None)
    return times


def metadata(scene: Scene, renderer_name: str, cfg_label: str) -> dict[str, str]:
    return {
        "lookdev:version": __version__,
        "lookdev:renderer": renderer_name,
        "lookdev:config": scene.config.text,
        "lookdev:config_label": cfg_label,
        "lookdev:environment": str(scene.environment_path() or "none"),
        "lookdev:mesh": str(scene.mesh_path()),
        "lookdev:settings": json.dumps(scene.settings(), sort_keys=True),
        "lookdev:samples": str(scene.samples),
        "Software": f"lookdev {__version__}",
    }


def render_to_file(scene: Scene, out: Path, log=None, measure: bool = False) -> RenderResult:
    log = log or (lambda msg: print(msg, file=sys.stderr))
    out = Path(out)
    check_output_path(out)
    cfg = scene.shader_config()
    check_environment_choices(cfg, scene.environment_path() is not None)
    from ..io.memory_budget import check_render

    check_render(scene.width, scene.height, maps=bool(scene.maps))
    ctx = headless_context()
    renderer = Renderer(ctx)
    load_ms = load_scene_assets(renderer, scene, log)
    if scene.maps:
        from .map_textures import check_scene_maps

        check_scene_maps(scene.maps, renderer.frame_config(cfg, scene), renderer.mesh.mesh)
    size = (scene.width, scene.height)
    target = Offscreen(ctx, size)
    try:
        rgb = target.frame(renderer, scene, cfg, measure=measure)
        exposed = renderer.read_hdr(size) * np.float32(2.0 ** scene.params["exposure"])
        name = renderer_string(ctx)
        meta = metadata(scene, name, renderer.frame_config(cfg, scene).label())
        notes, logged = render_notes(renderer, scene)
        for note in notes[logged:]:                       # the mesh's were logged on loading
            log(f"note: {note}")
        if notes:
            meta["lookdev:notes"] = "\n".join(notes)
        write_render(out, exposed, rgb, meta)
    finally:
        target.release()
    return RenderResult(out, size, name, scene.config.text, dict(renderer.last_times.ms), load_ms)


def render_notes(renderer: Renderer, scene: Scene) -> tuple[list[str], int]:
    """Every note of a render, each once: the mesh's (lookdev.mesh.parts.mesh_notes, logged when it loads), then
    those of the textures the frame read (MapTextures.notes); and how many are the mesh's. The render's metadata
    keeps them all as `lookdev:notes`."""
    from ..mesh.parts import mesh_notes

    mesh = getattr(renderer.mesh, "mesh", None)
    notes = mesh_notes(mesh, scene.mesh_materials) if mesh is not None else []
    return notes + [n for n in dict.fromkeys(renderer.maps.notes) if n not in notes], len(notes)


def write_render(out: Path, exposed: np.ndarray, rgb: np.ndarray, meta: dict[str, str]) -> None:
    """The checked, atomic write of a render: .exr the linear pixels (exposure applied), .png the display ones."""
    from ..io.images import write_exr_atomic, write_png_atomic

    if out.suffix.lower() == ".exr":
        check_image(exposed, exposed)
        write_exr_atomic(out, exposed, meta)
    else:
        check_image(exposed, rgb)
        write_png_atomic(out, rgb, meta)


def check_image(hdr: np.ndarray, written: np.ndarray) -> None:
    """No NaN pixel reaches a file, and a black image is refused rather than written silently.

    hdr: the linear render (exposure applied); written: the pixels that would go to the file."""
    bad = ~np.isfinite(hdr)
    if bad.any():
        count = int(bad.any(axis=-1).sum())
        raise LookdevError(f"the render has {count} non-finite pixels; nothing was written "
                           "(this is a bug in a shading model: please report the settings)")
    if not written.any():
        raise LookdevError("the render is black everywhere; nothing was written "
                           "(check the exposure, the environment intensity and the lights)")

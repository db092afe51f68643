"""Specular anti-aliasing figures (specular_aa = geometric): `lookdev report`'s section and
benchmarks/bench_specular_aa.py (docs/antialiasing.md) measure them with this module:

1. flicker under a turntable: the bundled shader ball with a generated normal map of bumps (a height field
   h = sin(2 pi u / p) sin(2 pi v / p) of period p texels and peak slope 0.6, written as a tangent-space map), the
   Eq 1 lobe at s = 2048, one directional light and the bundled environment, ACES; the camera orbits the ball in
   N frames of a small yaw step (the ball turns under fixed lights). Per frame: one sample with specular_aa =
   none, one sample with geometric, and the 64-sample supersampled image (`--samples 64`: R2 jitter, box filter,
   specular_aa = none) as the reference. Flicker = the mean absolute difference of successive frames' display-
   referred values (sRGB in [0, 1], three channels) over the highlight pixels: the mesh pixels where any image of
   the pair (every variant, both frames) has a display luminance (Rec. 709) of at least 0.5. The
   flicker excess of an image = its flicker less the reference's; the claim is excess(geometric) <=
   excess(none) / 2, the excesses taken by their size (an image that flickers less than the reference is as far
   from it). Also, over the same pixels, the RMSE of each one-sample image to the reference and each image's mean
   display luminance (the reference averages linear light before the tone curve, so its highlight pixels are
   brighter than a one-sample image's: the widening moves them towards it);
2. bias on a flat and on a gently curved surface without a normal map: a 2 x 2 square facing the camera, and a
   unit sphere (icosphere, 5 subdivisions, about 250 pixels across at 480x270: the normal turns by about 0.5
   degree per pixel at its centre), s = 2048, the same light and environment, one sample: the relative
   difference of the mean linear radiance over the mesh pixels, |mean(geometric) - mean(none)| / mean(none), and
   the mean absolute per-pixel difference relative to the mean, mean |geometric - none| / mean(none); the claim
   is a relative difference of the mean under 1%.

Each figure is given for lookdev's pixel-filter variance (geometric: sigma^2 = 1/12, the box of its supersampling)
and for the paper's listing's sigma^2 = 0.25 (geometric_sigma2_0.25).
"""

from __future__ import annotations

import contextlib
import math
import tempfile
from pathlib import Path

import numpy as np

SHININESS = 2048.0
PAPER_VARIANCE = 0.25   # Tokuyoshi and Kaplanyan 2019's listing's sigma^2 (lookdev's: its box filter's, 1/12)
HIGHLIGHT_LUMA = 0.5
LIGHT = (0.6, 0.8, 0.7)
BASE_COLOR = (0.04, 0.04, 0.04)   # a dark glossy material: the highlights are what the pixels show


def bumps_map(path: Path, size: int, period: float, slope: float = 0.6) -> None:
    """A tangent-space normal map of h = sin(k x) sin(k y), k = 2 pi / period (texels), of peak slope `slope`."""
    from ..io.images import write_exr_atomic
    from ..shading.normal_map import encode

    k = 2.0 * math.pi / period
    y, x = np.mgrid[0:size, 0:size] + 0.5
    gx = slope * np.cos(k * x) * np.sin(k * y)
    gy = slope * np.sin(k * x) * np.cos(k * y)
    n = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    write_exr_atomic(path, np.ascontiguousarray(encode(n.reshape(-1, 3)).reshape(size, size, 3), np.float32))


def luma(img: np.ndarray) -> np.ndarray:
    return img @ np.array([0.2126, 0.7152, 0.0722])


def _scene(size, mesh="shaderball"):
    from ..scene.scene import Light, Scene

    scene = Scene(mesh=mesh, width=size[0], height=size[1])
    scene.set_lights([Light(LIGHT)])
    scene.params.set("shininess", SHININESS)
    scene.params.set("base_color", BASE_COLOR)
    return scene


def _renderer(ctx, scene):
    from ..render.headless import load_scene_assets
    from ..render.renderer import Renderer

    renderer = Renderer(ctx)
    load_scene_assets(renderer, scene)
    return renderer


@contextlib.contextmanager
def _screen_variance(value):
    """Programs built with another pixel-filter variance than lookdev's (the define is read from
    lookdev/registry/constants.py whenever a program is specified, and is part of its key)."""
    from ..registry import constants

    old = constants.SPECULAR_AA_SCREEN_VARIANCE
    constants.SPECULAR_AA_SCREEN_VARIANCE = old if value is None else value
    try:
        yield
    finally:
        constants.SPECULAR_AA_SCREEN_VARIANCE = old


def _images(renderer, scene, size, cfgs) -> tuple[dict, np.ndarray]:
    """name -> (display-referred image, linear HDR image) of each (cfg, samples, sigma^2 or None), and the pixels
    the mesh covers at the pixel centres (the G-buffer of the first, one-sample image)."""
    from .scenes import mesh_mask
    from ..shading.tonemap import display

    out, mask = {}, None
    for name, (cfg, samples, variance) in cfgs.items():
        with _screen_variance(variance):
            renderer.render_samples(scene, size, cfg, samples)
        hdr = renderer.read_hdr(size).astype(np.float64)
        if mask is None:
            mask = mesh_mask(renderer, size, hdr)
        out[name] = (display(hdr, scene.params["exposure"], scene.tonemap), hdr)
    return out, mask


def _configs(samples_reference: bool) -> dict:
    from ..registry.config import parse_config

    none, geometric = (parse_config(f"bp-lambert:specular_aa={m}") for m in ("none", "geometric"))
    out = {"none": (none, 1, None), "geometric": (geometric, 1, None),
           "geometric_sigma2_0.25": (geometric, 1, PAPER_VARIANCE)}
    if samples_reference:
        out["reference_64"] = (none, 64, None)
    return out


def turntable(ctx, size, frames: int = 9, step: float = 0.1, period: float = 4.0, map_size: int = 512,
              frame_png=None) -> dict:
    """Item 1 of the module docstring; `frame_png`: also write the middle frame there (write_frame)."""
    from ..maps.spec import MapSpec

    cfgs = _configs(True)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bumps.exr"
        bumps_map(path, map_size, period)
        scene = _scene(size)
        scene.maps = {"normal": MapSpec("normal", path)}
        renderer = _renderer(ctx, scene)
        yaw0 = scene.camera.yaw
        seq, masks = [], []
        for i in range(frames):
            scene.camera.yaw = yaw0 + i * step
            images, mask = _images(renderer, scene, size, cfgs)
            seq.append(images)
            masks.append(mask)
    flicker = {name: [] for name in cfgs}
    error = {name: [] for name in cfgs}
    level = {name: [] for name in cfgs}
    pixels = []
    for a, b, ma, mb in zip(seq, seq[1:], masks, masks[1:]):
        bright = np.zeros(ma.shape, bool)
        for name in cfgs:
            bright |= (luma(a[name][0]) >= HIGHLIGHT_LUMA) | (luma(b[name][0]) >= HIGHLIGHT_LUMA)
        mask = bright & ma & mb
        pixels.append(int(mask.sum()))
        for name in cfgs:
            flicker[name].append(float(np.abs(b[name][0][mask] - a[name][0][mask]).mean()))
            error[name].append(float(np.sqrt(np.mean((b[name][0][mask] - b["reference_64"][0][mask]) ** 2))))
            level[name].append(float(luma(b[name][0][mask]).mean()))
    out = {"frames": frames, "yaw_step_deg": step, "map": f"{map_size}x{map_size}, period {period:g} texels",
           "highlight_pixels_mean": float(np.mean(pixels))}
    for name in cfgs:
        out[f"flicker_{name}"] = float(np.mean(flicker[name]))
        out[f"highlight_luma_{name}"] = float(np.mean(level[name]))
    for name in (n for n in cfgs if n != "reference_64"):
        out[f"excess_{name}"] = out[f"flicker_{name}"] - out["flicker_reference_64"]
        out[f"rmse_to_reference_{name}"] = float(np.mean(error[name]))
    # a negative excess (less flicker than the reference: the lobe widened past what the pixel averages) counts
    # by its size
    for name in ("geometric", "geometric_sigma2_0.25"):
        out[f"excess_ratio_{name}_to_none"] = abs(out[f"excess_{name}"]) / out["excess_none"]
    out["target_met"] = out["excess_ratio_geometric_to_none"] <= 0.5
    if frame_png is not None:
        write_frame(Path(frame_png), seq[len(seq) // 2], size)
    return out


def write_frame(path: Path, images: dict, size) -> None:
    """One turntable frame: none | geometric | the 64-sample reference, side by side, and below each the middle
    third enlarged 3x (nearest texel); an 8-bit sRGB PNG."""
    from ..io.images import write_png_atomic

    w, h = size
    panels = [images[n][0] for n in ("none", "geometric", "reference_64")]
    crops = [np.repeat(np.repeat(p[h // 3: h // 3 + h // 3, w // 3: w // 3 + w // 3], 3, 0), 3, 1)[:h, :w]
             for p in panels]
    strip = np.concatenate([np.concatenate(panels, axis=1), np.concatenate(crops, axis=1)], axis=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_png_atomic(path, np.ascontiguousarray(np.clip(np.round(strip * 255.0), 0, 255).astype(np.uint8)))


def _flat_and_curved_meshes():
    import trimesh

    from ..mesh.load import from_trimesh

    square = trimesh.Trimesh(vertices=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]],
                             process=False)
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    return {"square": from_trimesh(square, "square"), "sphere": from_trimesh(sphere, "sphere")}


def bias(ctx, size) -> dict:
    """Item 2 of the module docstring."""
    scene = _scene(size)
    renderer = _renderer(ctx, scene)
    scene.camera.yaw = scene.camera.pitch = 0.0
    cfgs = _configs(False)
    out = {}
    for name, mesh in _flat_and_curved_meshes().items():
        renderer.set_mesh(mesh)
        renderer._gbuffer_key = None
        images, mask = _images(renderer, scene, size, cfgs)
        none = images["none"][1][mask]
        mean = float(none.mean())
        out[name] = {"pixels": int(mask.sum())}
        for m in ("geometric", "geometric_sigma2_0.25"):
            geo = images[m][1][mask]
            out[name][m] = {"mean_relative_difference": abs(float(geo.mean()) - mean) / mean,
                            "mean_abs_difference_relative": float(np.abs(geo - none).mean()) / mean,
                            "max_abs_difference": float(np.abs(geo - none).max())}
    out["target_met"] = all(v["geometric"]["mean_relative_difference"] < 0.01 for v in out.values())
    return out


def measure(ctx, size=(480, 270), frames: int = 9, step: float = 0.1, period: float = 4.0, map_size: int = 512,
            frame_png=None) -> dict:
    """Both items of the module docstring, with the settings they ran with."""
    return {"size": list(size), "shininess": SHININESS,
            "scene": "shaderball under studio and one light, bp-lambert (Eq 1), base colour 0.04, aces",
            "turntable": turntable(ctx, size, frames, step, period, map_size, frame_png), "bias": bias(ctx, size)}


def markdown(result: dict) -> list[str]:
    """report.md's section: the turntable's flicker and error, the bias, against their targets."""
    from .output import table

    t, b = result["turntable"], result["bias"]
    rows = []
    for name, label in (("none", "none"), ("geometric", "geometric (sigma^2 = 1/12)"),
                        ("geometric_sigma2_0.25", "geometric, the listing's sigma^2 = 0.25")):
        rows.append([label, f"{t['flicker_' + name]:.4f}", f"{t['excess_' + name]:+.4f}",
                     "" if name == "none" else f"{t['excess_ratio_' + name + '_to_none']:.2f}",
                     f"{t['rmse_to_reference_' + name]:.3f}",
                     "" if name == "none" else f"{100 * b['sphere'][name]['mean_relative_difference']:.3f}%"])
    rows.append(["reference, 64 samples", f"{t['flicker_reference_64']:.4f}", "", "", "", ""])
    w, h = result["size"]
    return ["## Specular anti-aliasing", "",
            f"specular_aa (docs/antialiasing.md): a {w}x{h} turntable of {t['frames']} frames "
            f"{t['yaw_step_deg']:g} degree apart of the shader ball with a normal map of bumps ({t['map']}), "
            f"s = {result['shininess']:g}, one sample, against the 64-sample supersampled image; flicker = mean |frame "
            f"- previous frame| of the display values over the highlight pixels (about "
            f"{t['highlight_pixels_mean']:.0f}); excess = less the reference's; ratio = |excess| / none's excess "
            "(target <= 0.5); bias = |mean(geometric) - mean(none)| / mean(none) of the linear radiance on a "
            f"sphere without a normal map (target < 1%; a flat square: "
            f"{b['square']['geometric']['mean_relative_difference']:.0%}).", "",
            table(["one sample", "flicker", "excess", "ratio", "RMSE to the reference", "bias (sphere)"], rows), ""]

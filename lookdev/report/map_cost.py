"""What texture maps cost, and how far the glTF roughness conversion is from GGX.

GPU side (`gpu_rows`): the bundled shader ball (it has UVs) under the timing environment and one light, bp-lambert,
with no map, one, two and four mapped parameters and a normal map alone. Maps are synthetic 1024x1024 noise files
written to a temporary folder (a colour PNG, float EXRs). Each case is drawn twice per round: "shading" with the
G-buffer reused (what a value edit costs: the surface pass and its lookups) and "frame" with the G-buffer redrawn
(what a moving camera costs: the geometry pass also writes UVs, their derivatives and, for a normal map, the tangent
frame). Finish-fenced wall clock of the renderer's geometry + surface sections, interleaved rounds (the cases in a
shuffled order, each a frame then a value edit), medians; ratio = median over rounds of the case / the no-map case
of that round. A last case draws one map with 16x anisotropic filtering whatever the renderer's default (1x on
a software rasteriser, lookdev.maps.textures.default_anisotropy). Quick mode: 256x256 maps, no anisotropic case.

Numpy side (`conversion_rows`): the glTF roughness r -> Blinn-Phong s = 2 / alpha^2 - 2 (alpha = r^2) conversion
(lookdev.mesh.gltf_material) against GGX of the same alpha: the normalised Blinn-Phong NDF D_bp = (s + 2) / (2 pi) cos^s
theta_h against D_ggx = alpha^2 / (pi (cos^2 theta_h (alpha^2 - 1) + 1)^2), both projected (D cos theta_h integrates
to 1 over the hemisphere): the L1 distance of the projected NDFs (0 = same distribution, 2 = disjoint), the ratio of
their peaks and of the half-vector angles holding half the distribution.
"""

from __future__ import annotations

import random
import tempfile
from pathlib import Path

import numpy as np

from ..maps.spec import MapSpec, parse_map_arg, shininess_from_roughness

CASES = (
    ("no map", ()),
    ("1 map: base_color", ("base_color",)),
    ("2 maps: + shininess", ("base_color", "shininess")),
    ("4 maps: + f0, specular_scale", ("base_color", "shininess", "f0", "specular_scale")),
    ("normal map", ("normal",)),
    ("1 map: base_color, 16x anisotropic", ("base_color",)),
)
ANISOTROPIC = 5          # the case drawn with 16x anisotropic filtering whatever the renderer's default
MAP_SIZE = 1024
MAX_SIZE = (640, 360)    # the image size of these rows at most: 16x anisotropic filtering on llvmpipe is slow


def _write_maps(folder: Path, n: int = MAP_SIZE) -> dict[str, MapSpec]:
    from ..io.images import write_exr_atomic, write_png_atomic
    from ..shading.normal_map import encode

    rng = np.random.default_rng(7)
    write_png_atomic(folder / "albedo.png", rng.integers(0, 256, (n, n, 3), dtype=np.uint8))
    write_exr_atomic(folder / "gloss.exr", rng.random((n, n, 1), dtype=np.float32))
    slope = rng.normal(0.0, 0.3, (n, n, 2))
    normal = encode(np.dstack([slope, np.ones((n, n))])).astype(np.float32)
    write_exr_atomic(folder / "normal.exr", np.ascontiguousarray(normal))
    return {"base_color": parse_map_arg("base_color=albedo.png", folder),
            "shininess": parse_map_arg("shininess=gloss.exr;range=4,4000;log=true", folder),
            "f0": parse_map_arg("f0=albedo.png;scale=0.08", folder),
            "specular_scale": parse_map_arg("specular_scale=gloss.exr", folder),
            "normal": parse_map_arg("normal=normal.exr", folder)}


def gpu_rows(size, rounds: int, env: str, ctx=None, progress=None, quick: bool = False) -> list[dict]:
    """The rows of the module docstring; `quick`: 256x256 maps and no 16x anisotropic case (a smoke run)."""
    from .scenes import Renderers, make_scene

    from ..render.map_textures import MapTextures

    renderers = Renderers(ctx)
    r = renderers.get(env)
    default_maps = r.maps
    aniso_maps = MapTextures(r.ctx)
    aniso_maps.anisotropy = 16.0
    with tempfile.TemporaryDirectory() as tmp:
        maps = _write_maps(Path(tmp), 256 if quick else MAP_SIZE)
        cases = CASES[:ANISOTROPIC] if quick else CASES
        scenes = []
        for label, names in cases:
            scene = make_scene("bp-lambert", env, 1)
            scene.maps = {name: maps[name] for name in names}
            scenes.append(scene)

        def draw(i: int, redraw: bool) -> float:
            if redraw:
                r._gbuffer_key = None
            r.maps = aniso_maps if i == ANISOTROPIC else default_maps
            r.render_hdr(scenes[i], size, measure=True)
            return r.last_times.ms.get("geometry", 0.0) + r.last_times.ms["surface"]

        for i in range(len(scenes)):          # compile, load and upload before timing
            draw(i, True)
        times = {(i, mode): [] for i in range(len(cases)) for mode in (False, True)}
        rng = random.Random(3)
        order = list(range(len(cases)))
        for _ in range(rounds):
            rng.shuffle(order)
            for i in order:                       # a moving-camera frame, then a value edit reusing its G-buffer
                times[(i, True)].append(draw(i, True))
                times[(i, False)].append(draw(i, False))
            if progress is not None:
                progress()
        r.maps = default_maps
        aniso_maps.release()
        default_maps.release()
    from ..render.map_textures import default_anisotropy

    rows = []
    for i, (label, names) in enumerate(cases):
        row = {"case": label, "maps": list(names), "rounds": rounds, "map_size": 256 if quick else MAP_SIZE,
               "anisotropy": 16.0 if i == ANISOTROPIC else default_anisotropy(r.ctx)}
        for redraw, key in ((False, "shading"), (True, "frame")):
            t = np.asarray(times[(i, redraw)])
            base = np.asarray(times[(0, redraw)])
            row[f"{key}_ms"] = float(np.median(t))
            row[f"{key}_ratio"] = float(np.median(t / base))
        rows.append(row)
    return rows


def _projected_ndfs(r: float, n: int = 20000):
    theta = (np.arange(n) + 0.5) / n * (np.pi / 2)
    c = np.cos(theta)
    alpha = r * r
    s = float(shininess_from_roughness(r))
    d_bp = (s + 2.0) / (2.0 * np.pi) * c ** s
    d_ggx = alpha ** 2 / (np.pi * (c * c * (alpha ** 2 - 1.0) + 1.0) ** 2)
    weight = c * np.sin(theta) * 2.0 * np.pi * (np.pi / 2 / n)     # projected solid angle of each ring
    return theta, s, d_bp * weight, d_ggx * weight


def conversion_rows(roughness=(0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9)) -> list[dict]:
    rows = []
    for r in roughness:
        theta, s, p_bp, p_ggx = _projected_ndfs(r)
        half = [float(np.degrees(theta[np.searchsorted(np.cumsum(p), 0.5 * p.sum())])) for p in (p_bp, p_ggx)]
        rows.append({"roughness": r, "alpha": r * r, "shininess": s,
                     "mass_bp": float(p_bp.sum()), "mass_ggx": float(p_ggx.sum()),
                     "l1": float(np.abs(p_bp - p_ggx).sum()),
                     "peak_ratio": float((s + 2.0) / 2.0 * (r * r) ** 2),    # D_bp(0) / D_ggx(0): 1 by construction
                     "half_angle_bp_deg": half[0], "half_angle_ggx_deg": half[1]})
    return rows


def markdown(result: dict) -> list[str]:
    from . import output

    size = result.get("size", ["?", "?"])
    lines = ["## Texture maps", "",
             f"Surface section of the bundled shader ball at {size[0]}x{size[1]}, bp-lambert, one light and the "
             "timing environment, "
             f"{result['gpu'][0]['map_size']}^2 synthetic maps; medians over "
             f"{result['gpu'][0]['rounds']} interleaved rounds; ratios "
             "against the no-map case of the same round. Shading: the G-buffer reused (a value edit); frame: the "
             "G-buffer redrawn with UVs, derivatives and (normal map) tangents (a moving camera).", ""]
    rows = [[g["case"] + ("" if g["case"].endswith("anisotropic") else f" ({g['anisotropy']:g}x)"),
             f"{g['shading_ms']:.2f}", f"{g['shading_ratio']:.3f}", f"{g['frame_ms']:.2f}",
             f"{g['frame_ratio']:.3f}"] for g in result["gpu"]]
    lines += [output.table(["maps", "shading ms", "shading ratio", "frame ms", "frame ratio"], rows), ""]
    lines += ["glTF roughness r to Blinn-Phong s = 2 / r^4 - 2 against GGX of alpha = r^2 (projected NDFs; L1 = "
              "integral of |D_bp - D_ggx| cos theta_h, 0 same, 2 disjoint; angles: half-vector angle holding half of "
              "each distribution):", ""]
    rows = [[f"{c['roughness']:.1f}", f"{c['shininess']:.4g}", f"{c['l1']:.3f}", f"{c['peak_ratio']:.3f}",
             f"{c['half_angle_bp_deg']:.2f}", f"{c['half_angle_ggx_deg']:.2f}"] for c in result["conversion"]]
    lines += [output.table(["r", "s", "L1", "peak bp / ggx", "half angle bp", "half angle ggx"], rows), ""]
    return lines

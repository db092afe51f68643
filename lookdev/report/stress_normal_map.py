"""`lookdev stress`, normal maps: a mapped normal facing away from the viewer (N.E < 0) must shade without a NaN,
a negative or a black pixel (shaders/render/normal_map.glsl turns it to the nearest normal with N.E = 0.01).

numpy: the mapped normal (lookdev.shading.normal_map) of tangent-space normals tilted 0 .. 180 degrees at eight
azimuths, for view vectors from normal to grazing (polar cosines 1 .. 1e-6), then the N.E fix; counted: a
non-finite normal and N.E below the floor (less 1e-9). (The materials at such normals are the main sweep's
grazing directions.)
GPU: the bundled shader ball (it has UVs) with a constant normal map of each tilt, under a constant environment
of 1 (no light), for the shipped configurations the run covers; counted: NaN / Inf, negative and black (all three
channels 0) mesh pixels.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

TILTS_DEG = (0.0, 45.0, 80.0, 90.0, 100.0, 135.0, 170.0, 180.0)


def _tangent_normals() -> np.ndarray:
    out = []
    for tilt in np.radians(TILTS_DEG):
        for phi in np.radians(np.arange(0.0, 360.0, 45.0)):
            out.append([math.sin(tilt) * math.cos(phi), math.sin(tilt) * math.sin(phi), math.cos(tilt)])
    return np.asarray(out)


def numpy_counts() -> dict:
    from ..shading import normal_map

    n_t = _tangent_normals()
    mu = np.array([1.0, 0.5, 0.1, 1e-3, 1e-6])
    E = np.stack([np.sqrt(1 - mu * mu), np.zeros_like(mu), mu], axis=1)
    texel = normal_map.encode(n_t)
    N0, T0 = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    counts = {"non_finite_normal": 0, "below_floor": 0}
    for e in E:
        mapped = normal_map.mapped_normal(np.tile(N0, (len(texel), 1)), np.tile(T0, (len(texel), 1)),
                                          np.ones(len(texel)), texel)
        fixed = normal_map.face_viewer(mapped, e)
        counts["non_finite_normal"] += int((~np.isfinite(fixed)).any(axis=1).sum())
        counts["below_floor"] += int(((fixed @ e) < normal_map.MIN_N_DOT_E - 1e-9).sum())
    return counts


def gpu_counts(configs, ctx, size=(96, 54)) -> dict:
    from ..environment.image import Environment
    from ..io.images import write_exr_atomic
    from ..maps.spec import MapSpec
    from ..shading.normal_map import encode
    from .scenes import Renderers, make_scene, mesh_mask

    renderers = Renderers(ctx)
    renderers._envs["constant_1"] = Environment.constant(1.0, 32, 64)
    r = renderers.get("constant_1")
    counts = {"nan_inf": 0, "negative": 0, "black": 0, "pixels": 0}
    worst = []
    with tempfile.TemporaryDirectory() as tmp:
        for tilt in TILTS_DEG:
            a = math.radians(tilt)
            path = Path(tmp) / f"tilt_{tilt:g}.exr"
            texel = encode([math.sin(a), 0.0, math.cos(a)]).astype(np.float32)
            write_exr_atomic(path, np.ascontiguousarray(np.broadcast_to(texel, (4, 4, 3))))
            for name, cfg in configs:
                scene = make_scene(name, "constant_1", 0)
                scene.maps = {"normal": MapSpec("normal", path)}
                r.render_hdr(scene, size, cfg)
                img = r.read_hdr(size)
                pix = img[mesh_mask(r, size, img)]
                bad = {"nan_inf": int((~np.isfinite(pix)).any(axis=-1).sum()),
                       "negative": int((pix < 0).any(axis=-1).sum()),
                       "black": int((pix == 0).all(axis=-1).sum())}
                for k, v in bad.items():
                    counts[k] += v
                counts["pixels"] += len(pix)
                if any(bad.values()):
                    worst.append({"config": name, "tilt_deg": tilt, **bad})
        r.maps.release()
    return {"counts": counts, "cases": worst[:10], "size": list(size)}


def run(ctx=None, names=None) -> dict:
    """`names`: the shipped configurations to render (default: all of them)."""
    from ..registry.config import CONFIGS

    configs = [(name, cfg) for name, (cfg, _) in CONFIGS.items() if names is None or name in names]
    npy = numpy_counts()
    gpu = gpu_counts(configs, ctx)
    problems = sum(npy.values()) + sum(v for k, v in gpu["counts"].items() if k != "pixels")
    return {"tilts_deg": list(TILTS_DEG), "numpy": npy, "gpu": gpu, "problems": problems}


def summary_lines(result: dict) -> list[str]:
    g = result["gpu"]["counts"]
    return [f"normal maps tilted {', '.join(f'{t:g}' for t in result['tilts_deg'])} deg (N.E < 0 turned to N.E = "
            f"0.01): numpy {result['numpy']}; GPU nan/inf {g['nan_inf']}, negative {g['negative']}, black "
            f"{g['black']} of {g['pixels']} mesh pixels; problems {result['problems']}"]

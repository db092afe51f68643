"""Cost of texture maps and the error of the glTF roughness conversion: the `lookdev report` rows of
lookdev/report/map_cost.py on their own, at a chosen size and number of rounds; and how far the per-vertex
tangents (lookdev/mesh/parts.py, interpolated) are from the tangent a per-pixel derivative frame would give
(Schueler 2006, "Normal mapping without precomputed tangents": within a triangle it is that triangle's own UV
tangent T_f), measured at every face centroid of a mesh as the angle between the interpolated tangent and T_f
projected into the plane of the interpolated normal (area-weighted quantiles).

Run: .venv/bin/python benchmarks/bench_maps.py [--size 640x360] [--rounds 8]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lookdev.render.context import headless_context, renderer_string  # noqa: E402
from lookdev.report import map_cost  # noqa: E402


def tangent_difference(mesh) -> dict:
    import numpy as np

    from lookdev.mesh.parts import tangents

    p, n, uv, f = (np.asarray(a, np.float64) for a in (mesh.positions, mesh.normals, mesh.uvs, mesh.indices))
    f = f.astype(np.int64)
    frame = tangents(p, n, uv, f).astype(np.float64)
    e1, e2 = p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-20
    t_face = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) / np.where(ok, det, 1.0)[:, None]
    n_c = n[f].mean(axis=1)
    n_c /= np.linalg.norm(n_c, axis=1, keepdims=True)
    t_c = frame[f, :3].mean(axis=1)

    def plane(v):
        v = v - n_c * (v * n_c).sum(1, keepdims=True)
        return v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-30)

    cos = np.clip((plane(t_c) * plane(t_face)).sum(1), -1.0, 1.0)
    angle = np.degrees(np.arccos(cos))[ok]
    area = (0.5 * np.linalg.norm(np.cross(e1, e2), axis=1))[ok]
    order = np.argsort(angle)
    cum = np.cumsum(area[order]) / area.sum()
    q = {f"p{int(k * 100)}": float(angle[order][np.searchsorted(cum, k)]) for k in (0.5, 0.9, 0.99)}
    return {"faces": int(ok.sum()), **q, "max": float(angle.max())}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="640x360")
    ap.add_argument("--rounds", type=int, default=8)
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    ctx = headless_context()
    print(f"{renderer_string(ctx)}; {size[0]}x{size[1]}, {args.rounds} rounds")
    result = {"gpu": map_cost.gpu_rows(size, args.rounds, "studio", ctx), "conversion": map_cost.conversion_rows(),
              "size": list(size)}
    print("\n".join(map_cost.markdown(result)))
    from lookdev.mesh.load import load_mesh
    from lookdev.scene.scene import Scene

    for name in ("shaderball", "teapot"):
        mesh = load_mesh(Scene(mesh=name).mesh_path())
        if mesh.uvs is not None:
            print(f"{name}: per-vertex tangent vs per-pixel derivative frame (degrees, area-weighted): "
                  f"{tangent_difference(mesh)}")


if __name__ == "__main__":
    main()

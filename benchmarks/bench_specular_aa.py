"""Specular anti-aliasing figures (specular_aa = geometric), measured in one run on this machine
(docs/antialiasing.md): the turntable's flicker against the 64-sample reference and the bias on a flat and a curved
surface, as lookdev/report/specular_aa.py measures them (its docstring says exactly what), at the sizes given here;
`lookdev report` carries the same figures in its section.

Run: .venv/bin/python benchmarks/bench_specular_aa.py [--size WxH] [--frames N] [--step DEG] [--period P]
     [--json out.json] [--images DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", default="480x270")
    parser.add_argument("--frames", type=int, default=9)
    parser.add_argument("--step", type=float, default=0.1, help="yaw per frame, degrees (a fraction of a pixel)")
    parser.add_argument("--period", type=float, default=4.0, help="bump period, texels")
    parser.add_argument("--map-size", type=int, default=512)
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument("--images", help="write the middle turntable frame (none | geometric | reference) into "
                        "this folder")
    args = parser.parse_args()
    from lookdev.render.context import headless_context, renderer_string
    from lookdev.report.specular_aa import measure

    size = tuple(int(v) for v in args.size.split("x"))
    ctx = headless_context()
    frame = Path(args.images) / "specular_aa_turntable.png" if args.images else None
    result = {"renderer": renderer_string(ctx),
              **measure(ctx, size, args.frames, args.step, args.period, args.map_size, frame)}
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

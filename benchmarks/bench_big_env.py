"""The environment size budget on a 16384x8192 EXR: wall time and peak memory (max RSS) of `lookdev render` (one
320x180 PNG) and `lookdev sh`, each in its own process, with the environment reduced on load to the working width
(lookdev/environment/reduce.py). The EXR (half float, zip, a smooth sky with a sun) is generated band by band into a
temporary folder and removed afterwards; it is never committed. Being smooth it compresses to about 1 MB, so a
photographic file of the same size adds decoding time (not memory: it is read in bands either way).
Run: .venv/bin/python benchmarks/bench_big_env.py [--width 16384]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lookdev.environment import latlong  # noqa: E402


def sky(d: np.ndarray) -> np.ndarray:
    """A smooth sky: a horizon gradient, a dim ground and a small sun of about 3e4 towards (0.4, 0.6, 0.7)."""
    sun = np.array([0.4, 0.6, 0.7]) / np.linalg.norm([0.4, 0.6, 0.7])
    y = d[..., 1:2]
    base = np.where(y > 0, 0.6 + 1.4 * y, 0.25 + 0.1 * y) * np.array([0.8, 0.9, 1.1])
    cos_sun = d @ sun
    disc = np.where(cos_sun > np.cos(np.radians(0.5)), 3.0e4, 0.0)[..., None]
    return (base + disc * np.array([1.0, 0.95, 0.85])).astype(np.float32)


def write_big_exr(path: Path, w: int, h: int, band: int = 256) -> None:
    spec = oiio.ImageSpec(w, h, 3, "half")
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), spec):
        raise SystemExit(f"cannot write {path}: {oiio.geterror()}")
    u = (np.arange(w) + 0.5) / w
    for y0 in range(0, h, band):
        y1 = min(y0 + band, h)
        v = (np.arange(y0, y1) + 0.5) / h
        uu, vv = np.meshgrid(u, v)
        pixels = sky(latlong.dir_from_uv(uu, vv))
        if not out.write_scanlines(y0, y1, 0, pixels):
            raise SystemExit(f"cannot write {path}: {out.geterror()}")
    out.close()


def measure(args: list[str]) -> tuple[float, float, str]:
    """(seconds, peak RSS in GB, stderr) of `python -m lookdev ARGS` in its own process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "lookdev", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"lookdev {' '.join(args)} failed:\n{err}")
    return seconds, usage.ru_maxrss / 1024 ** 2, err       # ru_maxrss is in KiB on Linux


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=16384, help="EXR width (the height is half)")
    args = parser.parse_args()
    w, h = args.width, args.width // 2
    with tempfile.TemporaryDirectory() as folder:
        exr = Path(folder) / "big.exr"
        t0 = time.perf_counter()
        write_big_exr(exr, w, h)
        print(f"generated {w}x{h} EXR ({exr.stat().st_size / 1e6:.0f} MB) in {time.perf_counter() - t0:.1f} s")
        seconds, gb, err = measure(["render", "--env", str(exr), "--size", "320x180", "--out",
                                    str(Path(folder) / "out.png")])
        note = next((line for line in err.splitlines() if "reduced to" in line), "(no reduction line)")
        print(f"render 320x180: {seconds:.1f} s, peak RSS {gb:.2f} GB\n  {note}")
        seconds, gb, _ = measure(["sh", str(exr), "--bands", "3"])
        print(f"sh --bands 3:   {seconds:.1f} s, peak RSS {gb:.2f} GB")


if __name__ == "__main__":
    main()

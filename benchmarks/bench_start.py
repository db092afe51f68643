"""Start to PNG of the default scene (`lookdev render --out x.png`): wall time of the whole process, with the
cache of environment-derived data (lookdev/environment/cache.py) cold (`--no-cache`: the prefiltered chain, SH and the
rest built in the run) and warm (read from a cache folder an earlier run filled). Mesa's own shader cache is kept
warm in a folder of its own for both, and so is Python's bytecode cache (PYTHONPYCACHEPREFIX, with
PYTHONDONTWRITEBYTECODE unset: an installed package has its .pyc files; a shell that sets that variable would
otherwise compile every module on every start), so the two differ by lookdev's cache only.
Run: .venv/bin/python benchmarks/bench_start.py [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(env: dict, out: Path, *extra: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "lookdev", "render", "--out", str(out), *extra], cwd=ROOT, env=env,
                   check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="lookdev-bench-start-") as tmp:
        tmp = Path(tmp)
        env = {**os.environ, "XDG_CACHE_HOME": str(tmp / "xdg"), "MESA_SHADER_CACHE_DIR": str(tmp / "mesa"),
               "PYTHONPATH": str(ROOT), "PYTHONPYCACHEPREFIX": str(tmp / "pycache")}
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        run(env, tmp / "x.png")                                   # fills the caches
        cold = [run(env, tmp / "x.png", "--no-cache") for _ in range(args.runs)]
        warm = [run(env, tmp / "x.png") for _ in range(args.runs)]
    print("| default scene, start to PNG | median | min | max |")
    print("|---|---:|---:|---:|")
    for name, times in (("cold (--no-cache)", cold), ("warm (cache)", warm)):
        print(f"| {name} | {statistics.median(times):.2f} s | {min(times):.2f} s | {max(times):.2f} s |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

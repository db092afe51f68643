"""Start to PNG of the default scene (`lookdev render --out x.png`): wall time of the whole process, with the
cache of environment-derived data (lookdev/environment/cache.py) cold (`--no-cache`: the prefiltered chain, SH and the
rest built in the run) and warm (read from a cache folder an earlier run filled). Mesa's own shader cache is kept
warm in a folder of its own for both, and so is Python's bytecode cache (PYTHONPYCACHEPREFIX, with
PYTHONDONTWRITEBYTECODE unset: an installed package has its .pyc files; a shell that sets that variable would
otherwise compile every module on every start), so the two differ by lookdev's cache only.
Run: .venv/bin/python benchmarks/bench_start.py [--runs 5] [--baseline OTHER_CHECKOUT]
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


def run(env: dict, out: Path, *extra: str, root: Path = ROOT) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "lookdev", "render", "--out", str(out), *extra], cwd=root,
                   env={**env, "PYTHONPATH": str(root)}, check=True, capture_output=True)
    return time.perf_counter() - t0


def environment(tmp: Path) -> dict:
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp / "xdg"), "MESA_SHADER_CACHE_DIR": str(tmp / "mesa"),
           "PYTHONPYCACHEPREFIX": str(tmp / "pycache")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def row(name: str, times: list[float]) -> str:
    return f"| {name} | {statistics.median(times):.2f} s | {min(times):.2f} s | {max(times):.2f} s |"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--baseline", type=Path, metavar="TREE",
                        help="another checkout of lookdev (an earlier commit, `git worktree add`): its warm start "
                             "and this tree's alternate, each with caches of its own, and their ratio is printed "
                             "(on a shared machine the ratio holds where the seconds do not)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="lookdev-bench-start-") as tmp:
        tmp = Path(tmp)
        if args.baseline is not None:
            trees = {"baseline": args.baseline.resolve(), "this tree": ROOT}
            envs = {name: environment(tmp / name.replace(" ", "-")) for name in trees}
            for name, root in trees.items():
                run(envs[name], tmp / "x.png", root=root)              # fills its caches
            times = {name: [] for name in trees}
            for _ in range(args.runs):
                for name, root in trees.items():
                    times[name].append(run(envs[name], tmp / "x.png", root=root))
            print("| default scene, start to PNG, warm | median | min | max |")
            print("|---|---:|---:|---:|")
            for name in trees:
                print(row(name, times[name]))
            ratio = statistics.median(times["this tree"]) / statistics.median(times["baseline"])
            print(f"ratio of the medians, this tree / baseline: {ratio:.2f}")
            return 0
        env = environment(tmp)
        run(env, tmp / "x.png")                                   # fills the caches
        cold = [run(env, tmp / "x.png", "--no-cache") for _ in range(args.runs)]
        warm = [run(env, tmp / "x.png") for _ in range(args.runs)]
    print("| default scene, start to PNG | median | min | max |")
    print("|---|---:|---:|---:|")
    for name, times in (("cold (--no-cache)", cold), ("warm (cache)", warm)):
        print(row(name, times))
    return 0


if __name__ == "__main__":
    sys.exit(main())

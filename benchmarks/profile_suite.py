"""Where a suite run's time goes, phase by phase, in one process: imports, the headless context, mesh and
environment loads, SH projection, the prefiltered chain, the irradiance table, program compiles, the draw, the
read-back, golden reads and the FLIP comparison. Each phase prints its wall-clock and CPU seconds (all threads of
this process): CPU / wall near 1 is a single-threaded phase, near the core count one that uses every core.

    .venv/bin/python benchmarks/profile_suite.py [--size 320x180] [--threads N]

The suite is the one of benchmarks/bench_suite.py (its goldens are rendered first, in a child process, and the
profiled run compares a changed material against them, as the benchmark does). `--threads N` sets llvmpipe's and
OpenMP's thread counts before the context exists (what a batch worker gets); the default leaves them as a user's
`lookdev test --jobs 1` has them.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

PHASES: dict[str, list[float]] = {}


def clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def account(name: str, start: tuple[float, float]) -> None:
    wall, cpu = clocks()
    entry = PHASES.setdefault(name, [0.0, 0.0, 0])
    entry[0] += wall - start[0]
    entry[1] += cpu - start[1]
    entry[2] += 1


def timed(owner, attr: str, name: str) -> None:
    """Wrap owner.attr so that its calls are accounted to `name`. Times are inclusive: 'draw' holds the SH
    projection, chain and compiles it triggers, the chain the compile of its own program."""
    original = getattr(owner, attr)

    @functools.wraps(original)
    def wrapper(*args, **kwargs):
        start = clocks()
        try:
            return original(*args, **kwargs)
        finally:
            account(name, start)

    setattr(owner, attr, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x180")
    parser.add_argument("--threads", type=int, help="LP_NUM_THREADS and OMP_NUM_THREADS for this process")
    args = parser.parse_args()
    if args.threads is not None:
        os.environ.update(LP_NUM_THREADS=str(args.threads), OMP_NUM_THREADS=str(args.threads))
    from bench_suite import suite_text

    with tempfile.TemporaryDirectory() as tmp:
        suite_path = Path(tmp) / "suite.toml"
        suite_path.write_text(suite_text(args.size))
        subprocess.run([sys.executable, "-m", "lookdev", "test", str(suite_path), "--update"], check=True,
                       capture_output=True)
        suite_path.write_text(suite_text(args.size).replace("tolerance = { flip_mean = 0.01 }",
                                                            "tolerance = { flip_mean = 1.0 }\n"
                                                            "params = { base_color = [0.5, 0.6, 0.3] }"))
        t_start = clocks()
        start = clocks()
        import flip_evaluator  # noqa: F401  (imported by the first comparison otherwise)

        from lookdev.environment import image as environment, irradiance, prefilter
        from lookdev.batch import executor
        from lookdev.mesh import load as mesh
        from lookdev.render import renderer, shaderlib
        from lookdev.testing import run as suite_run
        from lookdev.testing.suite import load_suite

        account("imports", start)
        timed(executor, "WorkerState", "context + renderer")
        timed(mesh, "load_mesh", "mesh load")
        timed(environment, "load_environment", "environment load")
        timed(environment.Environment, "sh_coefficients", "SH projection")
        timed(prefilter.PrefilteredEnvironment, "__init__", "prefiltered chain")
        timed(irradiance.IrradianceMap, "__init__", "irradiance table")
        timed(shaderlib.ProgramCache, "build", "program compile")
        timed(renderer.Renderer, "draw", "draw (inclusive)")
        timed(renderer.Renderer, "read_hdr", "HDR read-back")
        timed(suite_run, "read_golden", "golden read")
        timed(suite_run, "compare_arrays", "compare (FLIP + pixel metrics)")
        timed(flip_evaluator, "evaluate", "FLIP (flip_evaluator.evaluate)")
        suite = load_suite(suite_path)
        results = suite_run.run_suite(suite, suite.cases, executor.Executor(1))
        account("whole run", t_start)
    rows = {k: {"wall_s": round(w, 3), "cpu_s": round(c, 3), "cpu_per_wall": round(c / w, 2) if w > 0 else None,
                "calls": n} for k, (w, c, n) in PHASES.items()}
    print(json.dumps({"cases": len(results), "size": args.size, "threads": args.threads or "default",
                      "cores": os.cpu_count(), "load_average_1min": round(os.getloadavg()[0], 2),
                      "phases": rows}, indent=2))


if __name__ == "__main__":
    main()

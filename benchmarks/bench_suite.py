"""Suite run time with --jobs 1 against --jobs N (and a Dask LocalCluster), the way a user runs `lookdev test`:
whole commands, process start included, on an 8-case suite. The runs alternate and each setting keeps its best of
`--repeat` (the machine is noisy); the ratio comes from one run of this script, against the best single-process
run: `--jobs 1` as a user runs it (llvmpipe and FLIP's OpenMP use every core) and `--jobs 1` with one thread per
library (what a worker of `--jobs N` gets on 2 cores; on a loaded machine it is the faster one). The load average
is printed before and after every run. The Dask run's metrics are checked to equal the in-process ones.

The suite: the three bundled meshes under the three bundled environments in five shipped configurations, at
320x180, each case comparing a changed material against its golden (a real difference, so FLIP does its whole
work): a user's matrix of materials x lighting at a CI screenshot size. Three environments over two workers
means one environment cannot belong to one worker alone (the case the affinity queue and the shared chain
handle).

    .venv/bin/python benchmarks/bench_suite.py [--jobs 2] [--repeat 2] [--size 320x180] [--dask]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

CASES = [("shaderball", "studio", "bp-lambert"), ("shaderball", "courtyard", "bp-oren-nayar"),
         ("bunny", "studio", "layered-bp-lambert"), ("bunny", "courtyard", "layered-bp-oren-nayar"),
         ("teapot", "studio", "bp-on-full"), ("teapot", "courtyard", "bp-lambert"),
         ("shaderball", "sunset", "layered-bp-oren-nayar"), ("bunny", "sunset", "bp-oren-nayar")]
ONE_THREAD = {"LP_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def suite_text(size: str) -> str:
    lines = [f'[defaults]\nsize = "{size}"\ntolerance = {{ flip_mean = 0.01 }}\n']
    for i, (mesh, env, config) in enumerate(CASES):
        lines.append(f'[[case]]\nname = "c{i}_{mesh}_{config}"\nmesh = "{mesh}"\nenvironment = "{env}"\n'
                     f'config = "{config}"\n')
    return "\n".join(lines)


def cpu_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(suite: Path, args: tuple[str, ...], env: dict[str, str]) -> tuple[float, float, str]:
    """Wall-clock and CPU seconds (the command and all its processes) of one `lookdev test` run."""
    junit = suite.parent / f"junit{'_'.join(a.strip('-') for a in args)}.xml"
    cpu0, t0 = cpu_children(), time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "lookdev", "test", str(suite), "--junit", str(junit), *args],
                            capture_output=True, text=True, env={**os.environ, **env})
    seconds, cpu = time.perf_counter() - t0, cpu_children() - cpu0
    if result.returncode != 0:
        sys.exit(f"lookdev test {' '.join(args)} failed ({result.returncode}):\n{result.stdout}{result.stderr}")
    return seconds, cpu, result.stdout


def autogroup() -> str:
    """Whether the kernel shares the CPU between sessions (autogroups) rather than between processes: then,
    with other sessions busy, a session gets its share however many processes it runs."""
    try:
        return "on" if Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1" else "off"
    except OSError:
        return "unknown"


def metrics(stdout: str) -> list[str]:
    return [line.split("(")[0].strip() for line in stdout.splitlines() if line.startswith(("PASS", "FAIL"))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--size", default="320x180")
    parser.add_argument("--dask", action="store_true", help="also time --scheduler local and check its metrics")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        suite = Path(tmp) / "suite.toml"
        suite.write_text(suite_text(args.size))
        subprocess.run([sys.executable, "-m", "lookdev", "test", str(suite), "--update"], check=True,
                       capture_output=True)
        # a changed material, so each case compares a real difference (FLIP's cost depends on it)
        suite.write_text(suite_text(args.size).replace("tolerance = { flip_mean = 0.01 }",
                                                       "tolerance = { flip_mean = 1.0 }\n"
                                                       "params = { base_color = [0.5, 0.6, 0.3] }"))
        best, cpu, outputs, loads = {}, {}, {}, []
        settings = {"jobs 1": (("--jobs", "1"), {}), "jobs 1, one thread": (("--jobs", "1"), ONE_THREAD),
                    f"jobs {args.jobs}": (("--jobs", str(args.jobs)), {})}
        if args.dask:
            settings[f"dask local {args.jobs}"] = (("--scheduler", "local", "--jobs", str(args.jobs)), {})
        for _ in range(args.repeat):
            for label, (flags, env) in settings.items():
                load = os.getloadavg()[0]
                seconds, cpu_s, out = run(suite, flags, env)
                loads.append([label, round(load, 2), round(os.getloadavg()[0], 2), round(seconds, 2)])
                if seconds < best.get(label, float("inf")):
                    best[label], cpu[label] = seconds, cpu_s
                outputs[label] = metrics(out)
        base_label = min(("jobs 1", "jobs 1, one thread"), key=best.get)
        base = best[base_label]
        report = {"cases": len(CASES), "size": args.size, "best_of": args.repeat,
                  "seconds": {k: round(v, 2) for k, v in best.items()},
                  "best_single_process": base_label,
                  "ratio_to_best_single_process": {k: round(v / base, 3) for k, v in best.items()},
                  "cpu_seconds_of_best": {k: round(v, 2) for k, v in cpu.items()},
                  "cores": os.cpu_count(), "sched_autogroup": autogroup(),
                  "runs_label_load_before_after_seconds": loads,
                  "same_metrics_as_jobs_1": {k: outputs[k] == outputs["jobs 1"] for k in outputs}}
        cases = ET.parse(Path(tmp) / "junitjobs_1.xml").getroot().find("testsuite").get("tests")
        report["junit_testcases"] = int(cases)
        print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()

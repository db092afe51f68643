"""Suite run time with --jobs 1 against --jobs N (and a Dask LocalCluster), the way a user runs `lookdev test`:
whole commands, process start included, on an 8-case suite. The runs alternate and each setting keeps its best of
`--repeat` (the machine is noisy); the ratio comes from one run of this script. The Dask run's metrics are
checked to equal the in-process ones.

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
         ("shaderball", "studio", "layered-bp-oren-nayar"), ("bunny", "courtyard", "bp-oren-nayar")]


def suite_text(size: str) -> str:
    lines = [f'[defaults]\nsize = "{size}"\ntolerance = {{ flip_mean = 0.01 }}\n']
    for i, (mesh, env, config) in enumerate(CASES):
        lines.append(f'[[case]]\nname = "c{i}_{mesh}_{config}"\nmesh = "{mesh}"\nenvironment = "{env}"\n'
                     f'config = "{config}"\n')
    return "\n".join(lines)


def cpu_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(suite: Path, *args: str) -> tuple[float, float, str]:
    """Wall-clock and CPU seconds (the command and all its processes) of one `lookdev test` run."""
    junit = suite.parent / f"junit{'_'.join(a.strip('-') for a in args)}.xml"
    cpu0, t0 = cpu_children(), time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "lookdev", "test", str(suite), "--junit", str(junit), *args],
                            capture_output=True, text=True)
    seconds, cpu = time.perf_counter() - t0, cpu_children() - cpu0
    if result.returncode != 0:
        sys.exit(f"lookdev test {' '.join(args)} failed ({result.returncode}):\n{result.stdout}{result.stderr}")
    return seconds, cpu, result.stdout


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
        best, cpu, outputs = {}, {}, {}
        load_before = os.getloadavg()[0]
        settings = {"jobs 1": ("--jobs", "1"), f"jobs {args.jobs}": ("--jobs", str(args.jobs))}
        if args.dask:
            settings[f"dask local {args.jobs}"] = ("--scheduler", "local", "--jobs", str(args.jobs))
        for _ in range(args.repeat):
            for label, flags in settings.items():
                seconds, cpu_s, out = run(suite, *flags)
                if seconds < best.get(label, float("inf")):
                    best[label], cpu[label] = seconds, cpu_s
                outputs[label] = metrics(out)
        base = best["jobs 1"]
        report = {"cases": len(CASES), "size": args.size, "best_of": args.repeat,
                  "seconds": {k: round(v, 2) for k, v in best.items()},
                  "ratio_to_jobs_1": {k: round(v / base, 3) for k, v in best.items()},
                  "cpu_seconds_of_best": {k: round(v, 2) for k, v in cpu.items()},
                  "cores": os.cpu_count(), "load_average_1min": [round(load_before, 2), round(os.getloadavg()[0], 2)],
                  "same_metrics_as_jobs_1": {k: outputs[k] == outputs["jobs 1"] for k in outputs}}
        cases = ET.parse(Path(tmp) / "junitjobs_1.xml").getroot().find("testsuite").get("tests")
        report["junit_testcases"] = int(cases)
        print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()

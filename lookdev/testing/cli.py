"""`lookdev compare` and `lookdev test`: the screenshot-test commands. Exit codes: 0 within the tolerances,
1 over them, 2 on bad input (the message says what is wrong; nothing is written)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from ..errors import LookdevError


# -- lookdev compare -------------------------------------------------------------------------------------------
def add_compare_arguments(p) -> None:
    from .compare import DEFAULT_FLIP_THRESHOLD, METRICS

    p.add_argument("reference", help="reference image (PNG: LDR-FLIP, EXR: HDR-FLIP)")
    p.add_argument("test", help="test image of the same size and kind")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.add_argument("--heatmap", metavar="OUT.png", help="write the FLIP error map (magma)")
    p.add_argument("--strip", action="store_true", help="with --heatmap: write reference | test | error instead")
    p.add_argument("--threshold", action="append", metavar="METRIC=VALUE",
                   help=f"exit 1 when METRIC is over VALUE (psnr: under); repeatable; metrics: {', '.join(METRICS)}")
    p.add_argument("--flip-threshold", type=float, default=DEFAULT_FLIP_THRESHOLD, metavar="F",
                   help=f"the FLIP level 'fraction' counts pixels over (default {DEFAULT_FLIP_THRESHOLD})")


def cmd_compare(args) -> int:
    from .compare import check_flip_threshold, compare_files, format_value, magma, parse_threshold, strip_files
    from .report import check_output_file_folder

    thresholds = dict(parse_threshold(t) for t in args.threshold or [])
    flip_threshold = check_flip_threshold(args.flip_threshold, "--flip-threshold")
    if args.strip and not args.heatmap:
        raise LookdevError("--strip needs --heatmap OUT.png")
    from ..io.paths import refuse_overwriting_inputs

    refuse_overwriting_inputs([("--heatmap", args.heatmap)],
                              [("reference image", args.reference), ("test image", args.test)])
    if args.heatmap:
        if Path(args.heatmap).suffix.lower() != ".png":
            raise LookdevError(f"--heatmap '{args.heatmap}' must end in .png")
        check_output_file_folder(Path(args.heatmap), "--heatmap file")
    comparison = compare_files(args.reference, args.test, flip_threshold)
    failures = comparison.failures(thresholds)
    height, width = comparison.flip_map.shape
    if args.heatmap:
        from ..io.images import write_png_atomic

        hdr = comparison.dynamic_range == "HDR"
        picture = strip_files(args.reference, args.test, comparison.flip_map, hdr) if args.strip \
            else magma(comparison.flip_map)
        write_png_atomic(Path(args.heatmap), picture, {"Software": "lookdev compare"})
    m = comparison.metrics
    if args.json:
        out = {"reference": args.reference, "test": args.test, "dynamic_range": comparison.dynamic_range,
               "size": [width, height], "flip_threshold": flip_threshold,
               **{k: (None if math.isinf(v) else v) for k, v in m.items()},
               "identical": m["max_abs"] == 0.0, "thresholds": thresholds, "failures": failures,
               "pass": not failures}
        print(json.dumps(out, indent=2))
    else:
        print(f"FLIP ({comparison.dynamic_range}) mean {m['flip_mean']:.6f}  max {m['flip_max']:.4f}  "
              f"over {flip_threshold:g}: {m['fraction']:.4%} of pixels")
        print(f"RMSE {m['rmse']:.6g}  PSNR {format_value(m['psnr'])} dB  max abs {m['max_abs']:.6g}")
        for line in failures:
            print(f"over threshold: {line}")
        if args.heatmap:
            print(f"wrote {args.heatmap}")
    return 1 if failures else 0


# -- lookdev test ----------------------------------------------------------------------------------------------
def add_test_arguments(p) -> None:
    from ..batch.executor import add_executor_arguments

    p.add_argument("suite", help="suite TOML file: [[case]] tables, each a scene and a tolerance")
    p.add_argument("--update", action="store_true", help="render the cases and (re)write their goldens")
    p.add_argument("--case", action="append", metavar="NAME", help="only this case (repeatable)")
    p.add_argument("--report", metavar="DIR", help="write report.md and report.html (images of failing cases)")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML, one testcase per case")
    add_executor_arguments(p)
    from ..environment.cache import add_no_cache_argument

    add_no_cache_argument(p)


def cmd_test(args) -> int:
    from ..batch.executor import Progress, executor_from_args
    from .suite import load_suite
    from .report import check_output_file_folder, check_output_folder, write_junit, write_report
    from .run import jobs_for, result_line, run_suite, write_goldens

    from ..io.paths import check_path_text, refuse_overwriting_inputs

    for option in ("report", "junit"):
        if getattr(args, option):
            check_path_text(getattr(args, option), f"--{option}")
    suite = load_suite(args.suite)
    cases = suite.select(args.case)
    executor = executor_from_args(args)
    if args.update:
        if args.report or args.junit:
            raise LookdevError("--update writes goldens only; run again without it for --report or --junit")
        check_output_folder(suite.golden_dir, "golden folder")
    else:
        jobs_for(suite, cases, update=False)             # every golden present, before any render
        if args.report:
            check_output_folder(Path(args.report), "--report folder")
        if args.junit:
            check_output_file_folder(Path(args.junit), "--junit file")
    refuse_overwriting_inputs(suite_outputs(suite, cases, args), suite_inputs(suite, cases, args.update))
    t0 = time.perf_counter()
    progress = Progress(len(cases), "lookdev test")
    results = run_suite(suite, cases, executor, update=args.update, progress=progress)
    seconds = time.perf_counter() - t0
    if args.update:
        for path in write_goldens(suite, results):
            print(f"wrote {path}")
        print(f"{len(results)} golden(s) on {results[0].renderer} ({executor.describe()}, {seconds:.1f} s)")
        return 0
    width = max(len(c.name) for c in cases)
    for result in results:
        print(result_line(result, width))
    failed = sum(not r.passed for r in results)
    print(f"{len(results) - failed} passed, {failed} failed on {results[0].renderer} "
          f"({executor.describe()}, {seconds:.1f} s)")
    if args.report:
        print(f"wrote {write_report(Path(args.report), suite, results, seconds, executor.describe())}")
    if args.junit:
        print(f"wrote {write_junit(Path(args.junit), suite, results, seconds)}")
    return 1 if failed else 0


def suite_outputs(suite, cases, args) -> list[tuple[str, Path]]:
    """Every file `lookdev test` writes: the goldens (--update), the JUnit file and the report's files."""
    from .report import report_outputs

    if args.update:
        return [(f"golden of case '{case.name}'", suite.golden_path(case)) for case in cases]
    out = [("--junit", Path(args.junit))] if args.junit else []
    if args.report:
        out += report_outputs(Path(args.report), [c.name for c in cases])
    return out


def suite_inputs(suite, cases, update: bool) -> list[tuple[str, Path]]:
    """Every file `lookdev test` reads: the suite, each case's scene inputs and (without --update) its golden."""
    from ..scene.inputs import scene_inputs

    files = [("suite file", suite.path)]
    for case in cases:
        files += [(f"{label} of case '{case.name}'", path) for label, path in scene_inputs(case.scene)]
        if not update:
            files.append((f"golden of case '{case.name}'", suite.golden_path(case)))
    return files

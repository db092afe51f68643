"""Reports: `lookdev report` (error against run time of every approximation, the paper's cost-ratio targets, the
saving of leaving out what a scene does not need) and `lookdev stress` (stiff and extreme cases, white furnaces).

Modules: catalogue (what is compared), scenes (report scenes and renderers), timing (GPU cost), errors (error
against references), montecarlo (IBL ground truth), leaveout (specialised against uber programs, CPU-side work),
stress (the stability sweep), output (JSON, Markdown, plot, progress bar), run (the report command).
This file holds only the command-line glue, so that building the parser imports nothing heavy.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def add_report_arguments(p) -> None:
    p.add_argument("--quick", action="store_true",
                   help="small sizes, few frames, one environment, a subset of rows (CI; well under a minute)")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="folder for report.md, report.png and report.json (default docs/)")
    p.add_argument("--rows", metavar="KEY,...", help="only these catalogue rows (lookdev/report/catalogue.py)")
    p.add_argument("--rounds", type=int, metavar="N", help="timing rounds (frames per case)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print the whole report as JSON on stdout")
    p.add_argument("--force", action="store_true", help="replace report files already in --out")
    from ..batch.executor import add_executor_arguments

    add_executor_arguments(p)       # the image errors' Monte Carlo; timing stays in this process


def add_stress_arguments(p) -> None:
    p.add_argument("--quick", action="store_true", help="shipped configurations only, fewer parameter sets (CI)")
    p.add_argument("--out", default="stress", metavar="DIR",
                   help="folder for stress.json and the furnace/ images (default stress/)")
    p.add_argument("--config", action="append", metavar="NAME", help="only this configuration (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print the whole result as JSON on stdout")
    p.add_argument("--force", action="store_true", help="replace stress results already in --out")
    from ..batch.executor import add_executor_arguments

    add_executor_arguments(p)


REPORT_FILES = ("report.md", "report.png", "report.json")
STRESS_FILES = ("stress.json", "furnace")


def _out_dir(text: str, writes: tuple[str, ...] = (), force: bool = False) -> Path:
    """The output folder, created if needed, checked before any work: writable, and (without --force) holding
    none of the files `writes` names, so a default folder (docs/, stress/) is never replaced by accident."""
    import os

    from ..errors import LookdevError

    from ..io.paths import check_path_text

    out = check_path_text(text, "--out")
    if out.exists() and not out.is_dir():
        raise LookdevError(f"--out '{out}' exists and is not a folder")
    existing = [name for name in writes if (out / name).exists()]
    if existing and not force:
        raise LookdevError(f"--out '{out}' already holds {', '.join(existing)}; pass --force to replace them, "
                           "or give another --out folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LookdevError(f"--out '{out}': cannot create the folder: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise LookdevError(f"--out '{out}': the folder is not writable")
    return out


def report_command(args) -> int:
    from ..errors import LookdevError
    from . import catalogue, output
    from .run import Settings, run_report, summary_lines

    settings = Settings.for_mode(args.quick)
    if args.rows:
        keys = tuple(k.strip() for k in args.rows.split(",") if k.strip())
        unknown = [k for k in keys if k not in catalogue.BY_KEY]
        if unknown:
            raise LookdevError(f"unknown report rows {', '.join(unknown)}; known: {', '.join(catalogue.BY_KEY)}")
        settings.rows = keys
    if args.rounds is not None:
        if args.rounds < 2:
            raise LookdevError(f"--rounds must be >= 2, got {args.rounds}")
        settings.timing_rounds = args.rounds
    from ..batch.executor import executor_from_args

    executor = executor_from_args(args)
    executor.preflight()
    out = _out_dir(args.out, REPORT_FILES, args.force)
    result = run_report(settings, out, show_progress=not args.no_progress, executor=executor)
    if args.json:
        print(json.dumps(output._clean(result), indent=1))
    else:
        print("\n".join(summary_lines(result)))
        print(f"wrote {Path(args.out) / 'report.md'}, report.png, report.json")
    return 0


def stress_command(args) -> int:
    from ..registry.config import CONFIGS
    from ..errors import LookdevError
    from . import output, stress

    if args.config:
        known = {name for name, _, _ in stress.configurations(False)}
        unknown = [c for c in args.config if c not in known]
        if unknown:
            raise LookdevError(f"unknown stress configuration(s) {', '.join(unknown)}; shipped: {', '.join(CONFIGS)}")
    from ..batch.executor import executor_from_args

    executor = executor_from_args(args)
    executor.preflight()
    out = _out_dir(args.out, STRESS_FILES, args.force)

    def progress(total, label):
        return output.Progress(total, label, enabled=not args.no_progress)

    if not executor.in_process:
        from .batch import stress_in_batches

        result = stress_in_batches(args.quick, out, args.config, executor, not args.no_progress)
    else:
        result = stress.run(quick=args.quick, out_dir=out, progress_factory=progress, only=args.config)
    output.write_json(out / "stress.json", result)
    if args.json:
        print(json.dumps(output._clean(result), indent=1))
    else:
        print("\n".join(stress.summary_lines(result)))
        print(f"wrote {out / 'stress.json'} and {out / 'furnace'}/*.png")
    if not result["ok"]:
        print(f"lookdev stress: {len(result['shipped_failed'])} shipped configuration(s) report problems: "
              f"{', '.join(result['shipped_failed'])}", file=sys.stderr)
        return 1
    return 0

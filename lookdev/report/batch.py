"""`lookdev stress --jobs N / --scheduler`: the configurations are split into contiguous shares, each share runs
the same `stress.run` in a worker of the batch executor (its own headless context), and the rows are merged in
the order one process would have produced them."""

from __future__ import annotations

from pathlib import Path


def stress_share(task: tuple[bool, str | None, list[str]]) -> dict:
    """A task function: `stress.run` over some configurations, in whichever process runs it."""
    from . import stress

    quick, out, names = task
    return stress.run(quick=quick, out_dir=Path(out) if out else None, only=names)


def stress_in_batches(quick: bool, out: Path | None, only: list[str] | None, executor, progress: bool) -> dict:
    from ..executor import Progress
    from . import stress

    names = [name for name, _, _ in stress.configurations(quick) if not only or name in only]
    count = min(executor.jobs, len(names))
    bounds = [round(k * len(names) / count) for k in range(count + 1)]
    shares = [names[bounds[k]:bounds[k + 1]] for k in range(count)]
    results = executor.map(stress_share, [(quick, str(out) if out else None, s) for s in shares],
                           progress=Progress(len(shares), "stress", enabled=progress),
                           names=[", ".join(s) for s in shares])
    return merge(results)


def merge(results: list[dict]) -> dict:
    rows = [row for result in results for row in result["rows"]]
    failed = [r["config"] for r in rows if r["shipped"] and r["problems"]]
    settings = dict(results[0]["settings"], configurations=len(rows))
    return {**results[0], "settings": settings, "rows": rows, "shipped_failed": failed, "ok": not failed}

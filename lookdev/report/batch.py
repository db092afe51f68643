"""The report commands' independent work on the batch executor (lookdev/batch/executor.py: local processes or Dask),
merged in the order one process would have produced it, so the numbers are those of the in-process run:

- `lookdev stress --jobs N / --scheduler`: the configurations are split into contiguous shares, each share runs
  the same `stress.run` in a worker (its own headless context);
- `lookdev report --jobs N / --scheduler`: the image errors (errors.image_errors), one task per environment and
  Monte Carlo reference (the reference integral and the rows compared with it, which share its seeds), each
  running the same `image_errors` on its share in a worker that keeps its renderers between tasks. The timing
  phases stay in the calling process, alone on the machine."""

from __future__ import annotations

from pathlib import Path


def stress_share(task: tuple[bool, str | None, list[str]]) -> dict:
    """A task function: `stress.run` over some configurations, in whichever process runs it."""
    from . import stress

    quick, out, names = task
    return stress.run(quick=quick, out_dir=Path(out) if out else None, only=names)


def stress_in_batches(quick: bool, out: Path | None, only: list[str] | None, executor, progress: bool) -> dict:
    from ..batch.executor import Progress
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


# -- lookdev report: the image errors ---------------------------------------------------------------------------
_RENDERERS = None


def worker_renderers():
    """This process's report renderers (scenes.Renderers: one per environment, made on first use)."""
    global _RENDERERS
    if _RENDERERS is None:
        from .scenes import Renderers

        _RENDERERS = Renderers()
    return _RENDERERS


def image_error_share(task: tuple[tuple[str, ...], str, tuple[int, int], dict]) -> dict:
    """A task function: `errors.image_errors` of some catalogue rows (one Monte Carlo family) under one
    environment, in whichever process runs it."""
    from . import catalogue, errors

    keys, env, size, mc = task
    return errors.image_errors([catalogue.BY_KEY[k] for k in keys], [env], size, worker_renderers(), mc)


def image_errors_in_batches(rows: list, envs: list[str], size: tuple[int, int], mc: dict, executor,
                            progress: bool) -> dict:
    """`errors.image_errors(rows, envs, ...)` computed share by share on `executor`, merged."""
    from ..batch.executor import Progress
    from . import errors

    families = list(errors._mc_family_members(rows).values())
    tasks = [(tuple(r.key for r in members), env, tuple(size), dict(mc)) for env in envs for members in families]
    parts = executor.map(image_error_share, tasks, progress=Progress(len(tasks), "image errors", enabled=progress),
                         names=[f"{env}: {members[0].reference or members[0].config}" for env in envs
                                for members in families],
                         keys=[(env,) for env in envs for _ in families])
    return merge_image_errors(parts, rows, envs)


def merge_image_errors(parts: list[dict], rows: list, envs: list[str]) -> dict:
    """One `image_errors` result from those of its shares, which come in the in-process order (environment, then
    family), so each row's environments and the references keep that order."""
    from . import errors

    entries: dict[str, dict] = {}
    for part in parts:
        for entry in part["rows"]:
            merged = entries.setdefault(entry["key"], {k: v for k, v in entry.items() if k != "per_env"} | {
                "per_env": {}})
            merged["per_env"].update(entry["per_env"])
    return {"settings": {**parts[0]["settings"], "environments": list(envs)},
            "references": [ref for part in parts for ref in part["references"]],
            "rows": [errors.summarise_row(entries[row.key]) for row in rows]}

"""Report output: a progress bar on stderr, JSON, the Markdown tables and the error-against-time plot.

Nothing here measures anything; every number it writes comes from the report dictionary built by
`lookdev.report.run`.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..io.atomic import write_text_atomic


class Progress:
    """A one-line progress bar on stderr (`[#####.....] 12/40 label 3.1 s`), redrawn in place on a terminal and
    printed every 10% otherwise; `enabled=False` makes it silent."""

    def __init__(self, total: int, label: str, enabled: bool = True, stream=None, width: int = 30):
        self.total = max(int(total), 1)
        self.label = label
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.width = width
        self.done = 0
        self.t0 = time.perf_counter()
        self._tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_decile = -1

    def __call__(self, step: int = 1, note: str = "") -> None:
        self.done = min(self.done + step, self.total)
        if not self.enabled:
            return
        decile = self.done * 10 // self.total
        if not self._tty and decile == self._last_decile and self.done < self.total:
            return
        self._last_decile = decile
        filled = self.width * self.done // self.total
        bar = "#" * filled + "." * (self.width - filled)
        text = (f"[{bar}] {self.done}/{self.total} {self.label} {time.perf_counter() - self.t0:.1f} s"
                + (f" {note}" if note else ""))
        if self._tty:
            self.stream.write("\r" + text[:150].ljust(150))
            if self.done >= self.total:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._tty and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()


def _clean(value):
    """JSON-safe: numpy scalars and arrays to Python, non-finite floats to None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_json(path: Path, data: dict) -> None:
    write_text_atomic(Path(path), json.dumps(_clean(data), indent=1, sort_keys=False) + "\n")


def pct(x, digits: int = 2) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{100.0 * x:.{digits}f}%"


def num(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def table(headers: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both time and error (lower is better), sorted by time."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        t, e = points[i]
        if not (math.isfinite(t) and math.isfinite(e)):
            continue
        if e < best:
            front.append(i)
            best = e
    return front


def plot_error_time(path: Path, panels: list[dict], title: str) -> None:
    """One panel per approximation family: each approximation a point (relative cost, relative RMS error), the
    reference at error 0 drawn on the axis floor, and the family's Pareto front as a step line through its ringed
    members.
    panels: [{"title", "xlabel", "ylabel", "points": [{"label", "time", "error"}]}]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(panels)
    cols = max(1, min(3, n))
    rows = max(1, -(-n // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    if n == 0:       # rows chosen with --rows that leave no family of two measured points: the figure says so
        axes[0, 0].text(0.5, 0.5, "no approximation family\nwith two or more measured rows", ha="center",
                        va="center", fontsize=9)
    for ax, panel in zip(axes.ravel(), panels):
        pts = [p for p in panel["points"] if p["time"] is not None and p["error"] is not None]
        errors = [p["error"] for p in pts if p["error"] > 0]
        floor = (min(errors) / 3.0) if errors else 1e-4
        shown = [(p["time"], max(p["error"], floor)) for p in pts]
        for (t, e), p in zip(shown, pts):
            marker = "s" if p["error"] <= 0 else "o"
            ax.scatter([t], [e], marker=marker, s=28, zorder=3)
            ax.annotate(p["label"], (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
        front = pareto_front(shown)
        for i in front:     # the front's members ringed in the front's colour
            ax.scatter([shown[i][0]], [shown[i][1]], s=90, facecolors="none", edgecolors="tab:red", lw=1.0, zorder=4)
        if front:
            xs, ys = [], []
            for k, i in enumerate(front):
                t, e = shown[i]
                if k:
                    xs.append(t)
                    ys.append(ys[-1])
                xs.append(t)
                ys.append(e)
            ax.plot(xs, ys, "-", color="tab:red", lw=1.2, alpha=0.7, label="Pareto front", zorder=2)
            ax.legend(fontsize=7, loc="upper right")
        ax.set_yscale("log")
        ax.set_title(panel["title"], fontsize=9)
        ax.set_xlabel(panel["xlabel"], fontsize=8)
        ax.set_ylabel(panel["ylabel"], fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", alpha=0.25)
        if errors:
            ax.axhline(floor, color="grey", lw=0.6, ls=":")
            ax.text(ax.get_xlim()[0], floor, " reference (error 0)", fontsize=6, va="bottom", color="grey")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    tmp = Path(path).with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def write_markdown(path: Path, text: str) -> None:
    write_text_atomic(Path(path), text)

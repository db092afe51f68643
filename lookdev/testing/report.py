"""What a suite run leaves for people and CI: a Markdown and HTML report (per failing case: reference | new |
FLIP map and the metric table) and JUnit XML (one testcase per case)."""

from __future__ import annotations

import html
import os
import xml.etree.ElementTree as ET
from pathlib import Path

from .compare import METRICS, format_value, magma
from ..errors import LookdevError


def check_output_folder(path: Path, what: str) -> None:
    """A report folder: it may exist (as a writable folder) or be created in a writable folder."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise LookdevError(f"{what} '{path}' exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise LookdevError(f"{what} '{path}' cannot be written")
        return
    check_output_file_folder(path, what)


def check_output_file_folder(path: Path, what: str) -> None:
    """The folder a file (or a new folder) will be written in exists and is writable."""
    parent = Path(path).parent if str(Path(path).parent) else Path(".")
    if not parent.is_dir():
        raise LookdevError(f"{what} '{path}': folder '{parent}' does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise LookdevError(f"{what} '{path}': folder '{parent}' cannot be written")
    if Path(path).is_dir() and what.endswith("file"):
        raise LookdevError(f"{what} '{path}' is a folder")


REPORT_FILES = ("report.md", "report.html")
CASE_FILES = ("new.exr", "reference.png", "new.png", "flip.png")   # DIR/NAME/ of a failing case


def report_outputs(folder: Path, names) -> list[tuple[str, Path]]:
    """Every file `write_report` may write into `folder` for the cases `names` (any case may fail), labelled for
    the output rule (lookdev.io.paths)."""
    folder = Path(folder)
    out = [("--report file", folder / name) for name in REPORT_FILES]
    out += [(f"--report image of case '{name}'", folder / name / file) for name in names for file in CASE_FILES]
    return out


def _metric_rows(result) -> list[tuple[str, str, str]]:
    rows = []
    for key, value in result.metrics.items():
        bound = result.tolerance.get(key)
        limit = "" if bound is None else (">= " if METRICS[key][1] else "<= ") + format_value(bound)
        rows.append((key, format_value(value), limit))
    return rows


def write_report(folder: Path, suite, results, seconds: float, where: str) -> Path:
    """DIR/report.md and DIR/report.html; images of each failing case in DIR/NAME/."""
    from ..io.atomic import write_text_atomic
    from ..io.images import write_exr_atomic, write_png_atomic

    folder = Path(folder)
    folder.mkdir(exist_ok=True)
    failed = [r for r in results if not r.passed]
    md = [f"# {suite.path.name}: {len(results) - len(failed)} of {len(results)} cases pass", "",
          f"Rendered on {results[0].renderer if results else '?'} ({where}), {seconds:.1f} s.", "",
          "| case | result | flip_mean | rmse | psnr | max_abs |", "|---|---|---|---|---|---|"]
    page = [f"<h1>{html.escape(md[0][2:])}</h1>", f"<p>{html.escape(md[2])}</p>",
            "<table border=1 cellpadding=4><tr><th>case</th><th>result</th><th>flip_mean</th><th>rmse</th>"
            "<th>psnr</th><th>max_abs</th></tr>"]
    for r in results:
        cells = [format_value(r.metrics[k]) if k in r.metrics else "-" for k in ("flip_mean", "rmse", "psnr",
                                                                                   "max_abs")]
        md.append(f"| {r.name} | {r.status} | " + " | ".join(cells) + " |")
        page.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in [r.name, r.status, *cells]) + "</tr>")
    page.append("</table>")
    for r in failed:
        case_dir = folder / r.name
        case_dir.mkdir(exist_ok=True)
        md += ["", f"## {r.name}", ""] + [f"- {line}" for line in r.failures + r.notes]
        page += [f"<h2>{html.escape(r.name)}</h2><ul>"] + [f"<li>{html.escape(x)}</li>" for x in r.failures + r.notes]
        page.append("</ul>")
        if r.hdr is not None:
            write_exr_atomic(case_dir / "new.exr", r.hdr, r.metadata)
        if r.images:
            write_png_atomic(case_dir / "reference.png", r.images["reference"], {})
            write_png_atomic(case_dir / "new.png", r.images["new"], {})
            write_png_atomic(case_dir / "flip.png", magma(r.images["flip_map"]), {})
            md += ["", "| reference | new | FLIP error |", "|---|---|---|",
                   f"| ![]({r.name}/reference.png) | ![]({r.name}/new.png) | ![]({r.name}/flip.png) |"]
            page.append("<table><tr><th>reference</th><th>new</th><th>FLIP error</th></tr><tr>" + "".join(
                f'<td><img src="{html.escape(r.name)}/{n}.png"></td>' for n in ("reference", "new", "flip")) +
                "</tr></table>")
        if r.metrics:
            md += ["", "| metric | value | tolerance |", "|---|---|---|"]
            md += [f"| {k} | {v} | {t} |" for k, v, t in _metric_rows(r)]
            page.append("<table border=1 cellpadding=4><tr><th>metric</th><th>value</th><th>tolerance</th></tr>"
                        + "".join(f"<tr><td>{k}</td><td>{v}</td><td>{html.escape(t)}</td></tr>"
                                  for k, v, t in _metric_rows(r)) + "</table>")
    md_file, html_file = (folder / name for name in REPORT_FILES)
    write_text_atomic(md_file, "\n".join(md) + "\n")
    write_text_atomic(html_file, "<!doctype html><meta charset=utf-8><title>"
                      f"{html.escape(suite.path.name)}</title><body>" + "\n".join(page) + "</body>\n")
    return md_file


def write_junit(path: Path, suite, results, seconds: float) -> Path:
    """JUnit XML: one <testcase> per case; a failing case carries a <failure> with its broken bounds."""
    from ..io.atomic import write_bytes_atomic

    failures = sum(not r.passed for r in results)
    root = ET.Element("testsuites", tests=str(len(results)), failures=str(failures), errors="0",
                      time=f"{seconds:.3f}")
    ts = ET.SubElement(root, "testsuite", name=suite.path.stem, tests=str(len(results)), failures=str(failures),
                       errors="0", skipped="0", time=f"{seconds:.3f}")
    for r in results:
        tc = ET.SubElement(ts, "testcase", classname=f"lookdev.{suite.path.stem}", name=r.name,
                           time=f"{r.seconds:.3f}")
        metrics = ", ".join(f"{k}={format_value(v)}" for k, v in r.metrics.items())
        if not r.passed:
            failure = ET.SubElement(tc, "failure", message="; ".join(r.failures))
            failure.text = "\n".join(r.failures + r.notes + ([metrics] if metrics else []))
        out = ET.SubElement(tc, "system-out")
        out.text = "\n".join(([metrics] if metrics else []) + r.notes)
    write_bytes_atomic(Path(path), ET.tostring(root, encoding="utf-8", xml_declaration=True))
    return Path(path)

"""Every `lookdev` command printed in README.md and docs/*.md runs as printed, in an empty temporary folder.

Each fenced shell block is a session: its commands run in order in one folder (a later command may read what an
earlier one wrote, as `lookdev test --report` reads the goldens `--update` wrote). The files a command names as
the user's own (`asset.glb`, `albedo.png`, `dirs.npy`, the suite of docs/testing.md...) are made by USER_FILES below; any
other name must be bundled or written by an earlier command, so a doc naming an environment, preset, mesh or
flag that does not exist fails here. `[...]` marks an optional part: the command runs without it and with it.

Where a command is run otherwise than printed, CHANGED says how and why (each within the test's budget of well
under a minute in CI); SKIPPED names the commands that are only parsed here, and the test that runs them.
"""

import re
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lookdev.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL_LANGS = ("", "sh", "bash", "shell", "console")
COMMAND_RE = re.compile(r"^(?:\.venv/bin/)?lookdev\s+(.*)$")
FENCE_RE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)

# (first words, flag to add unless the command gives it, why)
CHANGED = [
    (("render", "--reference"), ("--size", "32x18"),
     "the ground truth at the default 1280x720 runs for minutes on llvmpipe; what is tested is that the "
     "command and its flags run"),
    (("render",), ("--size", "320x180"),
     "a render at the default 1280x720 takes ~5 s on llvmpipe and the README has seven; `render --out ball.png` "
     "runs at the default size (AS_PRINTED)"),
    (("view",), ("--frames", "2"), "a window: closed after two frames (run only with a display, under Xvfb)"),
    (("view",), ("--size", "320x180"), "a window: a small one"),
]
AS_PRINTED = {"render --out ball.png"}
SKIPPED = {
    ("report",): "parsed only: `lookdev report --quick` runs ~95 s; tests/report/test_report.py runs it in full",
    ("stress",): "parsed only: `lookdev stress --quick` runs ~25 s; tests/batch/test_batches.py runs it",
}
WINDOW = {("view",)}


def _png(path: Path, changed: int) -> None:
    """A smooth 64x64 gradient; `changed` pixels one level brighter (a new render that stays within tolerance)."""
    from lookdev.io.images import write_png_atomic

    x = np.linspace(40, 200, 64)
    image = np.stack(np.broadcast_arrays(x[None, :], x[:, None], np.full((64, 64), 120.0)), axis=2)
    image = image.astype(np.uint8)
    image.reshape(-1, 3)[:changed] += 1
    write_png_atomic(path, image)


def _glb(path: Path) -> None:
    import trimesh

    box = trimesh.creation.box()
    box.visual = trimesh.visual.TextureVisuals(uv=np.random.default_rng(0).random((len(box.vertices), 2)))
    box.export(path)


def _exr(path: Path) -> None:
    from lookdev.io.images import write_exr_atomic

    write_exr_atomic(path, np.full((8, 8, 1), 0.5, np.float32))


def _dirs(path: Path) -> None:
    from lookdev.render.gpu_eval import check_dirs

    l = np.array([[0.0, 0.6, 0.8], [0.0, 0.0, 1.0]])
    e = np.array([[0.0, -0.6, 0.8], [0.6, 0.0, 0.8]])
    np.save(path, check_dirs(np.stack([l, e], axis=1)))


def _suite(path: Path) -> None:
    blocks = [body for lang, body in FENCE_RE.findall((ROOT / "docs" / "testing.md").read_text())
              if lang == "toml" and "[[case]]" in body]
    assert len(blocks) == 1, "docs/testing.md should show one suite ([[case]]) in a ```toml block"
    path.write_text(blocks[0])


USER_FILES = {              # the files the docs name as the user's own, made here
    "asset.glb": _glb, "albedo.png": lambda p: _png(p, 0), "gloss.exr": _exr, "dirs.npy": _dirs,
    "golden.png": lambda p: _png(p, 0), "new.png": lambda p: _png(p, 5), "suite.toml": _suite,
}


def blocks() -> list[tuple[str, list[str]]]:
    """(where, commands) of each fenced shell block holding `lookdev` commands, in the docs' order."""
    out = []
    for doc in DOCS:
        text = doc.read_text()
        for match in FENCE_RE.finditer(text):
            if match.group(1) not in SHELL_LANGS:
                continue
            commands = [m.group(1) for line in match.group(2).splitlines()
                        if (m := COMMAND_RE.match(line.strip()))]
            if commands:
                line = text[:match.start()].count("\n") + 1
                out.append((f"{doc.relative_to(ROOT)}:{line}", commands))
    return out


def variants(command: str) -> list[list[str]]:
    """The argument lists of a printed command: without its [optional] parts, and with them."""
    words = shlex.split(command, comments=True)
    if not any(w.startswith("[") for w in words):
        return [words]
    plain, full, optional = [], [], False
    for w in words:
        start, end = w.startswith("["), w.endswith("]")
        bare = w.removeprefix("[").removesuffix("]")
        optional = optional or start
        full.append(bare)
        if not optional:
            plain.append(bare)
        if end:
            optional = False
    return [plain, full]


def as_run(words: list[str]) -> list[str]:
    if " ".join(words) in AS_PRINTED:
        return words
    out = list(words)
    for prefix, (flag, value), _why in CHANGED:
        if words[:1] == [prefix[0]] and all(p in words for p in prefix[1:]) and flag not in out \
                and not any(a.startswith(flag + "=") for a in out):
            out += [flag, value]
    return out


def _first(words) -> tuple:
    return (words[0],) if words else ()


def test_the_docs_hold_commands():
    found = [c for _, commands in blocks() for c in commands]
    assert len(found) >= 20 and any(c.startswith("compare") for c in found) and any(c.startswith("test ")
                                                                                     for c in found)


@pytest.mark.parametrize("where, commands", blocks(), ids=[w for w, _ in blocks()])
def test_docs_commands_run_as_printed(where, commands, tmp_path, monkeypatch, capsys, request):
    import os

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("LOOKDEV_PRESET_DIR", str(tmp_path / "presets"))   # no user presets shadowing bundled ones
    text = " ".join(commands)
    for name, make in USER_FILES.items():
        if re.search(rf"(?<![\w.]){re.escape(name)}(?![\w.])", text):
            make(tmp_path / name)
    display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    parser = build_parser()
    for command in commands:
        for words in variants(command):
            parser.parse_args(words)                      # every flag of the printed command exists
            if _first(words) in SKIPPED:
                continue
            if _first(words) in WINDOW and not display:
                continue                                  # window commands run in the Xvfb run of the suite
            args = as_run(words)
            t0 = time.perf_counter()
            rc = main(args)
            print(f"{time.perf_counter() - t0:6.2f} s  lookdev {' '.join(args)}", file=sys.__stderr__)
            captured = capsys.readouterr()
            assert "Traceback" not in captured.err, f"{where}: lookdev {' '.join(args)}\n{captured.err}"
            assert rc == 0, f"{where}: lookdev {' '.join(args)} exited {rc}\n{captured.err[-2000:]}"


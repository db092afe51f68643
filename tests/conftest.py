import atexit
import os
import shutil
import tempfile
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SHARED_DATA = ROOT.parent / "shared" / "data"

# The full tier: test files that cost tens of seconds each on a 2-core machine, and single tests marked `full`
# (a slow case in a file that is otherwise quick). The default `pytest` run (the fast tier, what a developer runs
# after a change) leaves them out; `bash scripts/test.sh` (the README's test command, CI) passes --full and runs
# everything. Naming a file on the command line runs it either way.
FULL_TIER = {
    "test_packaging.py": "builds and installs a wheel in a fresh virtual environment",
    "test_sheet.py": "renders contact sheets in worker processes",
    "test_mc_albedo.py": "refines the albedo quadrature by brute force",
    "test_report.py": "runs lookdev report --quick",
    "test_hostile_environments.py": "renders every hostile environment end to end",
    "test_batches.py": "starts process pools and Dask clusters",
    "test_pytest_plugin.py": "runs pytest sessions in subprocesses",
    "test_reference_render.py": "Monte Carlo references to their noise targets",
    "test_viewer_reference.py": "the viewer's reference lane under Xvfb",
    "test_viewer_layered_tiers.py": "a layered lane through every specular tier and its reference lane under Xvfb",
    "test_layered_tiers.py": "renders, a reference, a sheet and a suite of layered tiers in subprocesses",
    "test_prefilter.py": "prefiltered chains against their brute-force lobe averages",
    "test_docs_commands.py": "runs every command of README.md and docs/",
    "test_hostile_meshes.py": "hypothesis-mutated glTF and MTL files, each rendered",
    "test_interchange_export.py": "exports and validates every preset and configuration in three formats",
    "test_interchange_readback.py": "round trips every preset through three formats, rendered",
}

# the user cache of environment-derived data (lookdev/environment/cache.py) goes to a folder of this session, removed at its
# end: the suite never reads or fills the user's own; set here, so the commands the tests start inherit it
_CACHE = tempfile.mkdtemp(prefix="lookdev-test-cache-")
os.environ["XDG_CACHE_HOME"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, True)


@pytest.fixture(scope="session")
def gl_ctx():
    """The headless EGL context (Mesa llvmpipe here); GPU-tier tests use it."""
    from lookdev.render.context import headless_context

    return headless_context()


@pytest.fixture(autouse=True)
def _strict_numpy():
    with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
        yield


def pytest_addoption(parser):
    parser.addoption("--regenerate-goldens", action="store_true",
                     help="rewrite the golden images from the current renderer (llvmpipe only)")
    parser.addoption("--full", action="store_true",
                     help="run the full tier too (tests/conftest.py FULL_TIER; scripts/test.sh passes it)")


# The fast tier in two pytest-xdist workers: a bare `pytest` (no file, no node id, no -n, no --pdb) without a
# display runs as `pytest -n 2 --dist loadgroup`, as scripts/test.sh runs the full suite. A run that names a test
# stays in one process (a quick check, a debugger), and so does a run with a display, whose window tests time real
# frames that a second worker's load would disturb (scripts/test.sh runs them alone); `-n 0` keeps any run in one.
FAST_TIER_WORKERS = 2


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config):
    opt = config.option
    if (getattr(opt, "numprocesses", "absent") is None and not opt.usepdb and not opt.collectonly
            and not config.getoption("--full") and config.args_source != pytest.Config.ArgsSource.ARGS
            and "PYTEST_XDIST_WORKER" not in os.environ
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
        opt.numprocesses, opt.dist, opt.tx = FAST_TIER_WORKERS, "loadgroup", ["popen"] * FAST_TIER_WORKERS


def _named_files(config) -> set[Path]:
    """The test files named on the command line (a file or a node id in it)."""
    out = set()
    for arg in config.args:
        path = Path(arg.split("::")[0])
        path = path if path.is_absolute() else Path(config.invocation_params.dir) / path
        if path.is_file():
            out.add(path.resolve())
    return out


def _leave_out_full_tier(config, items):
    if config.getoption("--full"):           # the full run (CI) also checks that the tier names real files
        missing = sorted(n for n in FULL_TIER if not any((ROOT / "tests").rglob(n)))
        if missing:
            raise pytest.UsageError(f"tests/conftest.py FULL_TIER names files that do not exist: {missing}")
        return
    named = _named_files(config)
    kept, left = [], []
    for item in items:
        path = Path(str(item.path)).resolve()
        full = path.name in FULL_TIER or item.get_closest_marker("full") is not None
        (left if full and path not in named else kept).append(item)
    if left:
        config.hook.pytest_deselected(items=left)
        items[:] = kept
        config._lookdev_full_left = len(left)


def pytest_terminal_summary(terminalreporter, config):
    left = getattr(config, "_lookdev_full_left", 0)
    if left:
        terminalreporter.write_line(f"fast tier: {left} tests of the full tier left out "
                                    "(bash scripts/test.sh, or pytest --full, runs them)")
    elif config.pluginmanager.has_plugin("dsession") and not config.getoption("--full"):   # the workers collected
        terminalreporter.write_line("fast tier: the full tier left out (bash scripts/test.sh, or pytest --full, "
                                    "runs it)")


_DISPLAY_WORDS = ("glfw", "xdotool", "ViewerApp", "run_viewer", "mark.window")


def _uses_the_display(path: Path, seen: dict) -> bool:
    if path not in seen:
        text = path.read_text(errors="replace") if path.is_file() else ""
        seen[path] = any(word in text for word in _DISPLAY_WORDS)
    return seen[path]


def _one_worker_for_the_display(items) -> None:
    """Under pytest-xdist (scripts/test.sh runs -n 2 --dist loadgroup) every test of a file that opens windows or
    drives them with real X input runs in one worker: two workers' windows on one Xvfb display would take each
    other's keys and drags. Without xdist the group mark does nothing."""
    seen: dict = {}
    for item in items:
        if "window" in item.keywords or _uses_the_display(Path(str(item.path)), seen):
            item.add_marker(pytest.mark.xdist_group("display"))


def pytest_collection_modifyitems(config, items):
    """The full tier is left out unless asked for; tests that use the display share one xdist worker; window tests
    (marker `window`) need a display: without one they are skipped, saying how to get one."""
    _leave_out_full_tier(config, items)
    _one_worker_for_the_display(items)
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    skip = pytest.mark.skip(reason="needs a display (run under xvfb-run, as scripts/test.sh does)")
    for item in items:
        if "window" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(autouse=True)
def _viewers_start_at_one_sample(request, monkeypatch):
    """Viewers made by tests accumulate one sample when still (their frames go idle at once, as the tests of
    idling, redraws and keys expect); a test marked `accumulation` gets the shipped default."""
    if request.node.get_closest_marker("accumulation") is None:
        monkeypatch.setattr("lookdev.scene.supersample.VIEWER_SAMPLES", 1)

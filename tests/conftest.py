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

# the user cache of environment-derived data (lookdev/env_cache.py) goes to a folder of this session, removed at its
# end: the suite never reads or fills the user's own; set here, so the commands the tests start inherit it
_CACHE = tempfile.mkdtemp(prefix="lookdev-test-cache-")
os.environ["XDG_CACHE_HOME"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, True)


@pytest.fixture(scope="session")
def gl_ctx():
    """The headless EGL context (Mesa llvmpipe here); GPU-tier tests use it."""
    from lookdev.gl import headless_context

    return headless_context()


@pytest.fixture(autouse=True)
def _strict_numpy():
    with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
        yield


def pytest_addoption(parser):
    parser.addoption("--regenerate-goldens", action="store_true",
                     help="rewrite the golden images from the current renderer (llvmpipe only)")


def pytest_collection_modifyitems(config, items):
    """Window tests (marker `window`) need a display: without one they are skipped, saying how to get one."""
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    skip = pytest.mark.skip(reason="needs a display (run under xvfb-run, as scripts/test.sh does)")
    for item in items:
        if "window" in item.keywords:
            item.add_marker(skip)

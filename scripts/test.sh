#!/usr/bin/env bash
# Run the whole test suite (numpy tier, GPU tier on EGL, golden images, window tests under Xvfb): everything but
# the window tests in two pytest-xdist workers, then the window tests in one process (they time real frames and
# drive the window with real X input, which a second worker's load or windows would disturb).
set -euo pipefail
cd "$(dirname "$0")/.."
xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python -m pytest -q --full -n 2 --dist loadgroup -m "not window" "$@"
exec xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python -m pytest -q --full -m window "$@"

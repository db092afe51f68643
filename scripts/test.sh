#!/usr/bin/env bash
# Run the whole test suite (numpy tier, GPU tier on EGL, golden images, window tests under Xvfb).
set -euo pipefail
cd "$(dirname "$0")/.."
exec xvfb-run -a -s "-screen 0 1920x1080x24" .venv/bin/python -m pytest -q --full "$@"

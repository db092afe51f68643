#!/usr/bin/env bash
# Set everything up on Debian 12 (system packages, a virtual environment with lookdev installed), then render
# the bundled default scene to lookdev.png with no display. `--no-render` stops after the install.
set -euo pipefail
cd "$(dirname "$0")/.."
need_apt=()
for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 xvfb xauth xdotool; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if [ ${#need_apt[@]} -gt 0 ]; then
    SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test]"
# the Khronos glTF-Validator for the glTF export tests (tests/interchange/test_interchange_export.py skips without it)
if command -v npm >/dev/null 2>&1; then
    [ -d .cache/gltf-validator/node_modules/gltf-validator ] || npm install --silent --no-audit --no-fund \
        --prefix .cache/gltf-validator gltf-validator@2.0.0-dev.3.10 \
        || echo "setup: gltf-validator could not be installed; the glTF validation test will skip" >&2
fi
if [ "${1:-}" != "--no-render" ]; then
    .venv/bin/lookdev info
    .venv/bin/lookdev render --out lookdev.png
fi

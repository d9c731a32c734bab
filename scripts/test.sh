#!/usr/bin/env bash
# Quick start: set up everything the tests need on a fresh machine, then run the whole suite.
#  - .venv with splineview and its test extra (pytest, scipy)
#  - .venv-reference with the PyPI `splines` package (same import name as ours, so it lives
#    in its own virtualenv; tests drive it in a subprocess)
#  - Xvfb and xdotool (apt-get) for the window tests, and a virtual display started here
# Extra arguments go to pytest. Installs are pinned by requirements/constraints.txt;
# SPLINEVIEW_UNPINNED=1 bash scripts/test.sh tries the newest releases instead.
set -euo pipefail
cd "$(dirname "$0")/.."
SPLINEVIEW_EXTRAS=test bash scripts/setup.sh
if [ ! -x .venv-reference/bin/python ]; then
    "${PYTHON:-python3}" -m venv .venv-reference
fi
pins=(-c requirements/constraints.txt)
[ -n "${SPLINEVIEW_UNPINNED:-}" ] && pins=(--upgrade --upgrade-strategy eager)
.venv-reference/bin/python -m pip install --disable-pip-version-check -q "${pins[@]}" \
    "splines==0.3.3" numpy

need_apt=()
command -v Xvfb >/dev/null || need_apt+=(xvfb)
command -v xdotool >/dev/null || need_apt+=(xdotool)
command -v xwd >/dev/null || need_apt+=(x11-apps)
# cairosvg (the SVG tests' independent rasterizer) needs the cairo library.
ldconfig -p | grep -q 'libcairo\.so\.2' || need_apt+=(libcairo2)
if [ ${#need_apt[@]} -gt 0 ]; then
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi

# The Khronos glTF validator (npm package gltf-validator), for tests/test_mesh_export.py and
# tests/test_gltf_animation.py; tests find it under .tools/gltf-validator
# (SPLINEVIEW_GLTF_VALIDATOR names another folder). scripts/setup_validator.sh installs it.
bash scripts/setup_validator.sh

# A private virtual display for the window tests; stopped when this script exits. Xvfb
# picks a free display number itself (-displayfd), so a stale lock or a display left by
# another run cannot collide with ours.
display_file=$(mktemp)
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$display_file" >/dev/null 2>&1 &
xvfb_pid=$!
trap 'kill $xvfb_pid 2>/dev/null || true; rm -f "$display_file"' EXIT
for _ in $(seq 100); do
    [ -s "$display_file" ] && break
    sleep 0.1
done
if [ ! -s "$display_file" ]; then
    echo "scripts/test.sh: Xvfb did not start" >&2
    exit 1
fi
export DISPLAY=":$(head -n 1 "$display_file")"
export SPLINEVIEW_REFERENCE_PYTHON="$PWD/.venv-reference/bin/python"
# llvmpipe renders identically run to run with a fixed thread count.
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
# Not exec: the EXIT trap must still stop Xvfb when pytest is done.
status=0
.venv/bin/python -m pytest "$@" || status=$?
exit $status

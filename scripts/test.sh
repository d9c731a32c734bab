#!/usr/bin/env bash
# Quick start: set up everything the tests need on a fresh machine, then run the whole suite.
#  - .venv with splineview and its test extra (pytest, scipy)
#  - .venv-reference with the PyPI `splines` package (same import name as ours, so it lives
#    in its own virtualenv; tests drive it in a subprocess)
#  - Xvfb and xdotool (apt-get) for the window tests, and a virtual display started here
# Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
SPLINEVIEW_EXTRAS=test bash scripts/setup.sh
if [ ! -x .venv-reference/bin/python ]; then
    "${PYTHON:-python3}" -m venv .venv-reference
fi
.venv-reference/bin/python -m pip install --disable-pip-version-check -q "splines==0.3.3" numpy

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

# A private virtual display for the window tests; stopped when this script exits.
display_number=${SPLINEVIEW_TEST_DISPLAY:-97}
Xvfb ":$display_number" -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 &
xvfb_pid=$!
trap 'kill $xvfb_pid 2>/dev/null || true' EXIT
for _ in $(seq 50); do
    [ -e "/tmp/.X11-unix/X$display_number" ] && break
    sleep 0.1
done
export DISPLAY=":$display_number"
export SPLINEVIEW_REFERENCE_PYTHON="$PWD/.venv-reference/bin/python"
# llvmpipe renders identically run to run with a fixed thread count.
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
exec .venv/bin/python -m pytest "$@"

#!/usr/bin/env bash
# Quick start: set up, then show the built-in demo scene — in a window where a display
# exists, else rendered offscreen to splineview-demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/splineview "$@"

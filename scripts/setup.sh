#!/usr/bin/env bash
# Creates (or refreshes) the project's virtualenv in .venv and installs splineview into it.
# Usage: source-free; other scripts call it. SPLINEVIEW_EXTRAS=test installs the test extra.
# Every package is installed at the exact version requirements/constraints.txt pins (what CI
# tested); SPLINEVIEW_UNPINNED=1 upgrades to the newest releases pyproject.toml allows instead.
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    "$python" -m venv .venv
fi
extras=${SPLINEVIEW_EXTRAS:-}
spec="."
[ -n "$extras" ] && spec=".[$extras]"
pins=(-c requirements/constraints.txt)
[ -n "${SPLINEVIEW_UNPINNED:-}" ] && pins=(--upgrade --upgrade-strategy eager)
# Editable, so the tests exercise the working tree; quiet unless something fails.
.venv/bin/python -m pip install --disable-pip-version-check -q "${pins[@]}" -e "$spec"

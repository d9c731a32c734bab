#!/usr/bin/env bash
# Regenerates requirements/constraints.txt: the exact version of every package, direct and
# transitive, that a fresh machine installs for splineview with all its extras (and the PyPI
# `splines` package the tests drive in .venv-reference), resolved afresh to the newest
# releases that satisfy pyproject.toml. Run it after adding a dependency to pyproject.toml,
# then run the tests (bash scripts/test.sh) and commit both files together.
# Usage: bash scripts/lock.sh        (PYTHON=python3.11 picks the interpreter)
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
extras=$(
    "$python" -c 'import tomllib; print(",".join(sorted(tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"])))'
)
reference_pin=$(grep -o 'splines==[0-9.]*' scripts/test.sh)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m venv "$work/venv"
pip=("$work/venv/bin/python" -m pip --disable-pip-version-check -q)
# A plain (not editable) install: what a fresh machine resolves, nothing of this checkout's venv.
"${pip[@]}" install ".[$extras]" "$reference_pin"
out=requirements/constraints.txt
{
    echo "# Exact versions of everything splineview installs (all extras, and the reference"
    echo "# venv's $reference_pin), for Python $("$python" -c 'import sys; print(*sys.version_info[:2], sep=".")')."
    echo "# Used by scripts/setup.sh and scripts/test.sh via pip install -c; regenerate with"
    echo "# bash scripts/lock.sh; SPLINEVIEW_UNPINNED=1 ignores it (newest releases)."
    "$work/venv/bin/python" -m pip freeze --all --exclude-editable \
        | grep -v -i -E '^(splineview|pip|setuptools|wheel)( @|==)' | LC_ALL=C sort -f
} >"$out"
echo "wrote $out ($(grep -c '==' "$out") pins)"

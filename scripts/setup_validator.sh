#!/usr/bin/env bash
# Installs the Khronos glTF validator (npm package gltf-validator) into .tools/gltf-validator
# (or the folder SPLINEVIEW_GLTF_VALIDATOR names),
# for the tests that check our .glb files (animations, meshes). Idempotent: does nothing
# when it is there. scripts/test.sh calls it; so can anyone who wants the validator alone.
# Prints nothing unless it fails; without node/npm it says so and exits 0 (the tests that
# need the validator then skip locally and fail in CI, see tests/conftest.py `require`).
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=${SPLINEVIEW_GLTF_VALIDATOR:-.tools/gltf-validator}
if [ -f "$prefix/node_modules/gltf-validator/package.json" ]; then
    exit 0
fi
if ! command -v npm >/dev/null; then
    echo "scripts/setup_validator.sh: npm not found; the glTF validator is not installed" >&2
    exit 0
fi
mkdir -p "$prefix"
[ -f "$prefix/package.json" ] || echo '{"private": true}' > "$prefix/package.json"
# NB: not fatal: the tests that need the validator say what is missing (and fail in CI).
(cd "$prefix" && npm install --no-audit --no-fund --silent gltf-validator@2.0.0-dev.3.10 \
    >/dev/null) || echo "scripts/setup_validator.sh: could not install gltf-validator" >&2

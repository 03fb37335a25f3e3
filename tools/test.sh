#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds the release preset, runs every test.
# Usage: tools/test.sh [extra ctest arguments, e.g. -L unit or -R sim/]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
if [ -f web/package.json ]; then (cd web && npm ci --no-audit --no-fund --loglevel=error); fi
cmake --preset release
cmake --build --preset release -j "$(nproc)"
ctest --preset release "$@"

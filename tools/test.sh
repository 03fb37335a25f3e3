#!/usr/bin/env bash
# The whole test suite: installs dependencies, builds the release preset, runs every test.
# Usage: tools/test.sh [extra ctest arguments, e.g. -L unit or -R sim/]
# PDM_WERROR=ON (as .ci/run sets it) configures with -DPDM_WERROR=ON: any warning fails the build.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
if [ -f web/package.json ]; then (cd web && npm ci --no-audit --no-fund --loglevel=error); fi
cmake --preset release -DPDM_WERROR="${PDM_WERROR:-OFF}"
cmake --build --preset release -j "$(nproc)"
ctest --preset release "$@"

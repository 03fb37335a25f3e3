#!/usr/bin/env bash
# The main job on its embedded defaults: installs dependencies, builds pdm, runs
# `pdm reproduce` (extra arguments are passed on, e.g. --quick or -o run/).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target pdm
exec build/release/bin/pdm reproduce "$@"

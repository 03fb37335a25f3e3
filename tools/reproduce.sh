#!/usr/bin/env bash
# The main job on its embedded defaults: installs the Debian packages (tools/install-deps.sh) and
# the study page's npm packages (jsPsych, pinned in web/package-lock.json; the study-site stage
# copies them into the site), builds pdm, runs `pdm reproduce`. Extra arguments are passed on,
# e.g. tools/reproduce.sh --quick -o run/. Safe to run again: installed packages and a finished
# build are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
if [ -f web/package-lock.json ] &&
  { [ ! -f web/node_modules/.package-lock.json ] ||
    [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; }; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target pdm
exec build/release/bin/pdm reproduce "$@"

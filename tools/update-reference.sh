#!/usr/bin/env bash
# Regenerates tests/reproduce/reference/: the report of the default `pdm reproduce --quick` run (seed 1,
# ETH from ../shared), without timing.* (wall-clock) and without the MP4s (videos.sha256 lists
# them). tests/reproduce (Reproduce.QuickRunMatchesTheCommittedReference) checks it byte for byte.
# Usage: tools/update-reference.sh [BUILD_DIR]   (default build/release; pdm is built there)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
eth=../shared/data/trajectories/eth/obsmat.txt
[ -f "$eth" ] || { echo "update-reference: $eth not found (../shared must sit beside the checkout)" >&2; exit 1; }
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target pdm
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$build/bin/pdm" reproduce --quick -o "$tmp/run" --eth "$eth" --jobs 2
rm -f "$tmp/run/report/timing.md" "$tmp/run/report/timing.html"
find "$tmp/run/report" -name '.*' -exec rm -rf {} +
rm -rf tests/reproduce/reference.new
cp -r "$tmp/run/report" tests/reproduce/reference.new
rm -rf tests/reproduce/reference
mv tests/reproduce/reference.new tests/reproduce/reference
echo "tests/reproduce/reference/ regenerated ($(find tests/reproduce/reference -type f | wc -l) files); review with git diff --stat tests/reproduce/reference"

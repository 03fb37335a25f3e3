#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz, clang-14) and runs each for N seconds (default 60)
# on a corpus seeded from fuzz/corpus/<target>/ and the scenario files. New inputs go to
# build/fuzz/corpus/<target>/ (not committed); crashes are written to build/fuzz/artifacts/.
# Usage: tools/fuzz.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target scenario_fuzz
work=build/fuzz/corpus/scenario
mkdir -p "$work" build/fuzz/artifacts
cp fuzz/corpus/scenario/* scenarios/*.toml scenarios/examples/*.toml "$work/"
build/fuzz/fuzz/scenario_fuzz "$work" -max_total_time="$seconds" -max_len=16384 -timeout=10 \
  -artifact_prefix=build/fuzz/artifacts/ -print_final_stats=1

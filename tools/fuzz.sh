#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz, clang-14) and runs each for N seconds on a working
# corpus seeded from its committed seeds in fuzz/corpus/<name>/ (plus the scenario files for the
# scenario target). New inputs go to build/fuzz/corpus/<name>/ (not committed); crashes are
# written to build/fuzz/artifacts/<name>/ and make this script fail.
# Usage: tools/fuzz.sh [--seconds N] [target-name...]   (default: 60 s each, every target;
#        PDM_FUZZ_RUNS=N instead: N inputs each from the seeds, a fixed seed, the same everywhere)
set -euo pipefail
cd "$(dirname "$0")/.."

# Every fuzz target, by corpus name; the executable is build/fuzz/fuzz/<name>_fuzz.
targets=(scenario identify_import study_import model_file study_server tracker_observe)
# With PDM_FUZZ_RUNS, a target whose inputs are slow runs that many divided by its entry here:
# tracker_observe runs the whole estimator on every input (about 70 inputs/s under the fuzz
# instrumentation, against 2,500 to 20,000 for the parsers), so it gets a quarter of the runs.
declare -A runs_divisor=([tracker_observe]=4)

seconds=60
selected=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --seconds=*) seconds=${1#*=}; shift ;;
    [0-9]*) seconds=$1; shift ;;  # the older positional form: tools/fuzz.sh 60
    -h|--help) sed -n 2,6p "$0"; exit 0 ;;
    *) selected+=("$1"); shift ;;
  esac
done
[ ${#selected[@]} -gt 0 ] && targets=("${selected[@]}")

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]/%/_fuzz}"

failed=()
for name in "${targets[@]}"; do
  seeds=fuzz/corpus/$name
  [ -d "$seeds" ] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 2; }
  work=build/fuzz/corpus/$name
  artifacts=build/fuzz/artifacts/$name/
  mkdir -p "$work" "$artifacts"
  cp "$seeds"/* "$work/"
  if [ "$name" = scenario ]; then cp scenarios/*.toml scenarios/examples/*.toml "$work/"; fi
  # PDM_FUZZ_RUNS=N: a fixed number of inputs from a fresh working corpus with a fixed seed, so
  # the run is the same on every machine (what CI runs); otherwise $seconds of fuzzing.
  if [ -n "${PDM_FUZZ_RUNS:-}" ]; then
    rm -rf "$work" && mkdir -p "$work" && cp "$seeds"/* "$work/"
    runs=$(( PDM_FUZZ_RUNS / ${runs_divisor[$name]:-1} ))
    budget=(-runs="$runs")
    echo "== fuzz $name: $runs runs over $(ls "$work" | wc -l) inputs"
  else
    budget=(-max_total_time="$seconds")
    echo "== fuzz $name: ${seconds} s over $(ls "$work" | wc -l) inputs"
  fi
  if ! "build/fuzz/fuzz/${name}_fuzz" "$work" "${budget[@]}" -max_len=16384 \
      -seed=1 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts" -print_final_stats=1 \
      2> "build/fuzz/$name.log"; then
    tail -40 "build/fuzz/$name.log" >&2
    failed+=("$name")
  fi
  grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::new_units_added)' \
    "build/fuzz/$name.log" || true
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: crashes or errors in: ${failed[*]} (inputs in build/fuzz/artifacts/)" >&2
  exit 1
fi
budget_text="${seconds} s"
[ -n "${PDM_FUZZ_RUNS:-}" ] && budget_text="$PDM_FUZZ_RUNS runs (tracker_observe a quarter)"
echo "fuzz.sh: ${#targets[@]} targets, $budget_text each, no crashes"

#!/usr/bin/env bash
# The checks CI runs after tools/test.sh (the release build with PDM_WERROR=ON and every test):
#   1. format     tools/check-format.sh (clang-format 14 against .clang-format)
#   2. tidy       tools/clang-tidy.sh over the sources changed since $PDM_TIDY_BASE (default: the
#                 commit in tools/clang-tidy.clean, where the whole tree was last found clean;
#                 the whole tree takes ~9 min on 2 cores, too long for every CI run).
#                 PDM_TIDY_BASE=all checks all; so does a base not in the history.
#   3. fuzz       preset fuzz (clang-14), every target over its seed corpus (tools/fuzz.sh):
#                 $PDM_FUZZ_RUNS inputs each when set (CI), else $PDM_FUZZ_SECONDS s (default 30)
#   4. sanitize   preset debug (ASan + UBSan): the fast test binaries ($PDM_SANITIZER_TESTS),
#                 their tests labelled unit (slow binaries carry the label slow instead),
#                 less those matching $PDM_SANITIZER_EXCLUDE (many-seed statistical tests that
#                 take minutes under ASan and add no code paths, and the tests that run the pdm
#                 binary, which this step does not build)
# Prints the wall time of each step; stops at the first failure.
# Usage: tools/ci-checks.sh [step...]   (default: all four, in this order)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(format tidy fuzz sanitize)
fuzz_seconds=${PDM_FUZZ_SECONDS:-30}
tidy_base=${PDM_TIDY_BASE:-$(cat tools/clang-tidy.clean)}
sanitizer_tests=${PDM_SANITIZER_TESTS:-common_tests scenarios_tests regression_tests study_tests}
sanitizer_exclude=${PDM_SANITIZER_EXCLUDE:-^(regression/(Calibration|Recovery|RaterModels[A-Za-z]*|StudyPower)|scenarios/PdmSimulate)\.}

step_format() { tools/check-format.sh; }

step_tidy() {
  cmake --preset release >/dev/null  # compile_commands.json and the generated sources
  if [ "$tidy_base" = all ] || ! git rev-parse -q --verify "$tidy_base^{commit}" >/dev/null; then
    tools/clang-tidy.sh --build-dir build/release --all
  else
    tools/clang-tidy.sh --build-dir build/release --changed "$tidy_base"
  fi
}

step_fuzz() { tools/fuzz.sh --seconds "$fuzz_seconds"; }

step_sanitize() {
  cmake --preset debug >/dev/null
  # shellcheck disable=SC2086  # a list of target names
  cmake --build --preset debug -j "$(nproc)" --target $sanitizer_tests
  # Binaries not built above have no labels, so -L unit leaves them out.
  ctest --preset debug -L unit -E "$sanitizer_exclude"
}

for step in "${steps[@]}"; do
  declare -F "step_$step" >/dev/null || { echo "ci-checks: unknown step $step" >&2; exit 2; }
  echo "== ci-checks: $step"
  start=$(date +%s)
  "step_$step"
  echo "== ci-checks: $step passed in $(( $(date +%s) - start )) s"
done

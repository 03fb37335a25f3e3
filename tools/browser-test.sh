#!/usr/bin/env bash
# CTest's study_site/browser: runs web/tests (node's test runner driving Chromium) and reports
# a missing tool as a skip (exit 77) or, when PDM_REQUIRE_BROWSER is set (.ci/run sets it), as a
# failure naming what is missing. The suite itself skips when node_modules, the pdm binary,
# Chromium or ffmpeg is absent; that skip is turned into the same skip-or-fail decision here.
# Usage: tools/browser-test.sh   (PDM_BIN names the pdm binary under test)
set -uo pipefail
cd "$(dirname "$0")/../web"
required=${PDM_REQUIRE_BROWSER:-0}
[ "$required" = "0" ] && required=""

missing() {
  if [ -n "$required" ]; then
    echo "FAIL: $1, and PDM_REQUIRE_BROWSER is set"
    exit 1
  fi
  echo "skipped: $1"
  exit 77
}

command -v node >/dev/null 2>&1 || missing "node is not on PATH (Debian package nodejs)"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
node --test tests/ 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
[ "$rc" -ne 0 ] && exit "$rc"
if grep -q '# SKIP' "$log"; then
  missing "the browser suite skipped itself ($(grep -m1 -o '# SKIP.*' "$log"))"
fi
exit 0

#!/usr/bin/env bash
# Runs clang-tidy 14 with the repository's .clang-tidy over the C++ sources of a build tree's
# compile_commands.json and fails on any finding; prints the findings and a count per folder and
# check. Also the CMake target `clang-tidy` (all files).
# Usage: tools/clang-tidy.sh [--build-dir DIR] [--changed BASE | --all] [--jobs N]
#   --build-dir DIR  build tree with compile_commands.json (default build/release)
#   --changed BASE   only the sources that differ from git revision BASE, and the sources that
#                    include a header that differs (CI: BASE is the commit recorded in
#                    tools/clang-tidy.clean, where the whole tree was last checked clean)
#   --all            every source in the compilation database (default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=build/release
base=""
jobs=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --changed) base=$2; shift 2 ;;
    --all) base=""; shift ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "clang-tidy.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
tidy=${CLANG_TIDY:-clang-tidy-14}
command -v "$tidy" >/dev/null || { echo "clang-tidy.sh: $tidy not found (Debian package clang-tidy-14)" >&2; exit 2; }
db=$build/compile_commands.json
[ -f "$db" ] || { echo "clang-tidy.sh: no $db (configure the build first: cmake --preset release)" >&2; exit 2; }

# The repository's own sources in the database (generated files under build/ are left out).
mapfile -t sources < <(python3 - "$db" "$root" <<'PY'
import json, os, sys
db, root = sys.argv[1], sys.argv[2]
seen = set()
for entry in json.load(open(db)):
    path = os.path.normpath(os.path.join(entry["directory"], entry["file"]))
    rel = os.path.relpath(path, root)
    if not rel.startswith(("..", "build" + os.sep)) and rel not in seen:
        seen.add(rel)
        print(rel)
PY
)
if [ -n "$base" ]; then
  # The changed sources, plus every source that includes a changed header (by file name).
  mapfile -t changed < <(git diff --name-only "$base" -- '*.cpp' '*.cc' '*.h' '*.hpp' | sort -u)
  mapfile -t headers < <(printf '%s\n' "${changed[@]}" | grep -E '\.(h|hpp)$' || true)
  if [ ${#headers[@]} -gt 0 ]; then
    pattern=$(printf '%s\n' "${headers[@]}" | xargs -n1 basename | sed 's/\./\\./g' | paste -sd'|')
    mapfile -t -O "${#changed[@]}" changed < <(printf '%s\n' "${sources[@]}" |
      xargs grep -lE "#include [<\"]([^>\"]*/)?($pattern)[>\"]" 2>/dev/null || true)
  fi
  mapfile -t sources < <(comm -12 <(printf '%s\n' "${sources[@]}" | sort) <(printf '%s\n' "${changed[@]}" | sort -u))
fi
if [ ${#sources[@]} -eq 0 ]; then
  echo "clang-tidy: no sources to check"
  exit 0
fi

# Findings in the repository's headers count too (not in system or generated headers).
folders=$(find . -mindepth 1 -maxdepth 1 -type d ! -name build ! -name '.*' -printf '%f|' | sed 's/|$//')
header_filter="^$root/($folders)/"

log=$(mktemp)
trap 'rm -f "$log"' EXIT
echo "clang-tidy: ${#sources[@]} files, $jobs at a time"
status=0
printf '%s\n' "${sources[@]}" |
  xargs -P "$jobs" -I{} sh -c '"$0" -p "$1" --quiet --header-filter="$2" "$3" 2>/dev/null || echo "TIDY-FAILED $3"' \
    "$tidy" "$build" "$header_filter" {} > "$log" || status=1
grep -E '(warning|error): .*\[[a-z0-9.,-]+\]$' "$log" | sort -u > "$log.findings" || true
if [ -s "$log.findings" ]; then
  cat "$log.findings"
  echo "clang-tidy: findings per folder and check:"
  sed -E 's|^'"$root"'/||; s|^([^/]+)/.*\[([a-z0-9.,-]+)\]$|\1 \2|' "$log.findings" | sort | uniq -c | sort -rn
  status=1
fi
if grep -q '^TIDY-FAILED' "$log" && [ ! -s "$log.findings" ]; then
  grep '^TIDY-FAILED' "$log"
  status=1
fi
rm -f "$log.findings"
[ $status -eq 0 ] && echo "clang-tidy: no findings in ${#sources[@]} files"
exit $status

#!/usr/bin/env bash
# Fails when any C++ file of the checkout differs from .clang-format, naming each file. The
# formatter is pinned to Debian bookworm's clang-format 14 (other majors format differently).
# Usage: tools/check-format.sh [--fix]   (--fix rewrites the files in place instead)
# Also the CMake target `check-format`.
set -euo pipefail
cd "$(dirname "$0")/.."
pinned=14
formatter=${CLANG_FORMAT:-clang-format}
version=$("$formatter" --version 2>/dev/null | grep -oE 'version [0-9]+' | grep -oE '[0-9]+' || true)
if [ "$version" != "$pinned" ]; then
  echo "check-format: need clang-format $pinned (Debian package clang-format), found '${version:-none}'" >&2
  exit 2
fi

list_sources() {
  if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git ls-files -co --exclude-standard -- '*.cpp' '*.h' '*.hpp' '*.cc' | grep -v '^build/'
  else
    find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.h' -o -name '*.hpp' -o -name '*.cc' \) \
      -type f -print | sed 's|^\./||'
  fi
}

mapfile -t files < <(list_sources | sort)
if [ "${1:-}" = "--fix" ]; then
  "$formatter" -i "${files[@]}"
  echo "check-format: formatted ${#files[@]} files"
  exit 0
fi
# One run over every file; --dry-run -Werror reports each difference as "<file>:<line>:...".
mapfile -t differ < <("$formatter" --dry-run -Werror "${files[@]}" 2>&1 |
  grep -oE '^[^:]+:[0-9]+:[0-9]+: (error|warning)' | cut -d: -f1 | sort -u || true)
if [ ${#differ[@]} -gt 0 ]; then
  printf 'check-format: differs from .clang-format: %s\n' "${differ[@]}" >&2
  echo "check-format: ${#differ[@]} of ${#files[@]} files differ; fix with tools/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files match .clang-format (clang-format $version)"

#!/usr/bin/env bash
# Builds tests/capi (a C program) against the runtime-only prefix and runs it.
#   run.sh SOURCE PREFIX WORK
set -euo pipefail
source_dir=$1 prefix=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake -S "$source_dir/tests/capi" -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=$prefix"
cmake --build "$work"
"$work/tracker_c"

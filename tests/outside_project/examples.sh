#!/usr/bin/env bash
# Configures examples/ on its own against the runtime-only prefix (as another project would build
# them: find_package(pdmkit), no pdmkit-internal targets) and runs complementary_robot.
#   examples.sh SOURCE PREFIX WORK
set -euo pipefail
source_dir=$1 prefix=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake -S "$source_dir/examples" -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=$prefix"
cmake --build "$work"
out=$("$work/bin/examples/complementary_robot" 0.2 0.4)
echo "$out"
grep -q "d_des = 0.7000" <<< "$out" || { echo "FAIL: expected d_des = 0.7000 for 0.2 0.4" >&2; exit 1; }

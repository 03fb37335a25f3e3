#!/usr/bin/env bash
# Builds tests/outside_project against the runtime-only prefix and checks that its
# pedestrians.csv equals `pdm identify`'s, byte for byte, for the shared ETH sequence and a
# corridor simulated at 30 fps (`pdm simulate scenarios/corridor.toml`).
#   run.sh SOURCE PREFIX WORK PDM SHARED
set -euo pipefail
source_dir=$1 prefix=$2 work=$3 pdm=$4 shared=$5
eth=$shared/data/trajectories/eth/obsmat.txt
[ -f "$eth" ] || { echo "FAIL: $eth not found (../shared is required)" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cmake -S "$source_dir/tests/outside_project" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_PREFIX_PATH=$prefix"
cmake --build "$work/build"
"$pdm" simulate "$source_dir/scenarios/corridor.toml" -o "$work/corridor.csv" > /dev/null
status=0
for input in "$eth" "$work/corridor.csv"; do
  name=$(basename "$input" | cut -d. -f1)
  "$pdm" identify "$input" -o "$work/pdm_$name" --quiet > /dev/null
  "$work/build/robot_identify" "$input" "$work/outside_$name"
  if cmp "$work/pdm_$name/pedestrians.csv" "$work/outside_$name/pedestrians.csv"; then
    echo "$name: pedestrians.csv identical ($(($(wc -l < "$work/pdm_$name/pedestrians.csv") - 3)) pedestrians)"
  else
    diff "$work/pdm_$name/pedestrians.csv" "$work/outside_$name/pedestrians.csv" | head -5
    echo "FAIL: $name: the outside project's pedestrians.csv differs from pdm identify's" >&2
    status=1
  fi
done
exit $status

#!/usr/bin/env bash
# Times pdmkit's simulator step next to the reference library RVO2 2.0.3 on the dense grid and the
# Circle ring (bench/sim_layouts.h), 1 thread against RVO2 -O3 and 2 threads against RVO2 built
# with OpenMP. Both libraries run alternately inside one process (bench/sim_compare.cpp), so they
# share the machine's load; the whole table is repeated ROUNDS times and the median of the rounds
# is printed. Every line also checks that both produced bit-identical trajectories.
#
# RVO2 is compiled from ../shared/reference/rvo2/src into <build>/rvo2-ref/ (never into the
# repository). The release build must be configured (cmake --preset release).
#
#   bench/compare_rvo2.sh [--build build/release] [--rounds 3] [--sizes "250 1000 5000 20000"]
#                         [--threads "1 2"] [--layouts "grid ring"] [--reps 5]
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$repo/build/release"
rvo2_src="$repo/../shared/reference/rvo2/src"
rounds=3
sizes="250 1000 5000 20000"
threads_list="1 2"
layouts="grid ring"
reps=5

while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$(cd "$2" && pwd)"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    --threads) threads_list="$2"; shift 2 ;;
    --layouts) layouts="$2"; shift 2 ;;
    --reps) reps="$2"; shift 2 ;;
    *) echo "compare_rvo2.sh: unknown option '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done

if [[ ! -f "$rvo2_src/RVOSimulator.cc" ]]; then
  echo "compare_rvo2.sh: RVO2 sources not found at $rvo2_src (../shared beside the checkout)" >&2
  exit 1
fi
if [[ ! -f "$build/build.ninja" ]]; then
  echo "compare_rvo2.sh: $build is not a configured build (run: cmake --preset release)" >&2
  exit 1
fi

out="$build/rvo2-ref"
mkdir -p "$out/serial" "$out/openmp"

# RVO2 as its CMake Release build compiles it: -O3 -DNDEBUG, no FMA (x86-64 baseline).
build_rvo2() {  # <dir> [extra flags]
  local dir="$1"; shift
  local objs=()
  for src in "$rvo2_src"/*.cc; do
    local obj="$dir/$(basename "${src%.cc}").o"
    if [[ ! -f "$obj" || "$src" -nt "$obj" ]]; then
      g++ -std=c++17 -O3 -DNDEBUG -fPIC "$@" -I"$rvo2_src" -c "$src" -o "$obj"
    fi
    objs+=("$obj")
  done
  rm -f "$dir/librvo2.a"
  ar rcs "$dir/librvo2.a" "${objs[@]}"
}

echo "building pdm_sim and RVO2 (serial and OpenMP) into $out ..." >&2
cmake --build "$build" --target pdm_sim -j2 >&2
build_rvo2 "$out/serial"
build_rvo2 "$out/openmp" -fopenmp

# The driver links both libraries. pdm_sim is built with the project's flags (-O3,
# -ffp-contract=off); the driver itself only sets preferred velocities and times.
link_driver() {  # <rvo2 dir> <output>
  g++ -std=c++20 -O3 -DNDEBUG -ffp-contract=off -fopenmp -Wall -Wextra -Wpedantic \
    -I"$repo/sim/include" -I"$repo/common/include" -I"$rvo2_src" -I"$repo/bench" \
    "$repo/bench/sim_compare.cpp" -o "$2" \
    "$1/librvo2.a" "$build/sim/libpdm_sim.a" "$build/common/libpdm_common.a" \
    -lbox2d -lfmt -lcrypto
}
link_driver "$out/serial" "$out/sim_compare_serial"
link_driver "$out/openmp" "$out/sim_compare_openmp"

echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# layout agents threads pdm_ms rvo2_ms ratio bit_identical (round r)"
results="$(mktemp)"
trap 'rm -f "$results"' EXIT
status=0
for ((r = 1; r <= rounds; ++r)); do
  for layout in $layouts; do
    for n in $sizes; do
      for t in $threads_list; do
        driver="$out/sim_compare_serial"
        [[ "$t" -gt 1 ]] && driver="$out/sim_compare_openmp"
        line="$("$driver" "$layout" "$n" "$t" "$reps")" || status=1
        echo "$line (round $r)"
        echo "$line" >>"$results"
      done
    done
  done
done
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

echo
echo "| layout | agents | threads | pdmkit ms/step | RVO2 ms/step | RVO2 / pdmkit | bit-identical |"
echo "|---|---:|---:|---:|---:|---:|---|"
# Median over the rounds of each column (ratio: median of the per-round ratios).
awk '
  { key = $1 " " $2 " " $3; if (!(key in seen)) { order[++nk] = key; seen[key] = 1 }
    c = ++count[key]; pdm[key, c] = $5; ref[key, c] = $7; rat[key, c] = $9
    if ($11 != "yes") bad[key] = 1 }
  function med(arr, key, n,   i, j, v, t) {
    for (i = 1; i <= n; ++i) v[i] = arr[key, i]
    for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
    return n % 2 ? v[(n + 1) / 2] : 0.5 * (v[n / 2] + v[n / 2 + 1])
  }
  END {
    for (k = 1; k <= nk; ++k) {
      key = order[k]; split(key, f, " "); n = count[key]
      printf "| %s | %d | %d | %.3f | %.3f | %.2f | %s |\n", f[1], f[2], f[3],
             med(pdm, key, n), med(ref, key, n), med(rat, key, n), (key in bad) ? "NO" : "yes"
    }
  }' "$results"
exit "$status"

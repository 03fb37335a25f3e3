#!/usr/bin/env bash
# Configures, builds and installs the PDM_RUNTIME_ONLY tree of SOURCE into WORK/prefix (shared
# libraries, no Box2D, with the Python module and the C API), then fails if that configuration or
# what it installed refers to OSMesa, assimp, FFmpeg, SQLite or cairo (or the libraries need Box2D).
#   install_runtime.sh SOURCE WORK PYTHON
set -euo pipefail
source_dir=$1 work=$2 python=$3
build=$work/build
prefix=$work/prefix
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
rm -rf "$prefix"
cmake -S "$source_dir" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPDM_RUNTIME_ONLY=ON \
  -DBUILD_SHARED_LIBS=ON -DPDM_WITH_BOX2D=OFF -DPDM_BUILD_PYTHON=ON -DPDM_BUILD_CAPI=ON \
  "-DPython_EXECUTABLE=$python" "-DCMAKE_INSTALL_PREFIX=$prefix" "${launcher[@]}"
cmake --build "$build" -j2
cmake --install "$build"

forbidden='osmesa|assimp|avcodec|avformat|avutil|swscale|ffmpeg|sqlite|cairo'
status=0
if grep -Eio "[^ ]*($forbidden)[^ ]*" "$build/CMakeCache.txt" "$build/build.ninja" \
  "$prefix"/lib/cmake/pdmkit/*.cmake | sort -u; then
  echo "FAIL: the runtime-only configuration refers to the packages above" >&2
  status=1
fi
shopt -s nullglob
libs=("$prefix"/lib/libpdm_*.so)
if [ ${#libs[@]} -lt 7 ]; then
  echo "FAIL: expected the 7 shared runtime libraries in $prefix/lib, found ${#libs[@]}" >&2
  status=1
fi
for lib in "${libs[@]}"; do
  if readelf -d "$lib" | grep NEEDED | grep -Ei "$forbidden|box2d"; then
    echo "FAIL: $lib needs a library the runtime must not use" >&2
    status=1
  fi
  # The SO version: libpdm_x.so -> libpdm_x.so.0.1 -> libpdm_x.so.<version>.
  if ! readelf -d "$lib" | grep -q "SONAME.*libpdm_[a-z]*\.so\.0\.1\]"; then
    echo "FAIL: $lib has no SONAME libpdm_*.so.0.1" >&2
    status=1
  fi
done
# Only pdmkit's own symbols are exported: no fmt, nlohmann-json or Eigen code.
for lib in "${libs[@]}"; do
  if nm -D --defined-only -C "$lib" | grep -E " [TWVD] " | grep -vE " (pdm::|pdm_|typeinfo|vtable|VTT|guard variable|_init$|_fini$)" | head -5 | grep .; then
    echo "FAIL: $lib exports symbols outside pdm:: and pdm_*" >&2
    status=1
  fi
done
[ $status -eq 0 ] && echo "runtime-only install in $prefix: ${#libs[@]} libraries, no OSMesa/assimp/FFmpeg/SQLite/cairo"
exit $status

# One place for how pdmkit builds its libraries, programs and tests.
include_guard(GLOBAL)
include(GNUInstallDirs)

find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings and floating-point contract shared by every target. -ffp-contract=off keeps the
# simulator's float arithmetic identical to RVO2's evaluation order (no FMA contraction), which
# is what makes trajectories bit-identical across builds and thread counts.
add_library(pdm_build_flags INTERFACE)
target_compile_options(pdm_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -ffp-contract=off -fno-fast-math)
# CI builds with -DPDM_WERROR=ON (tools/test.sh under .ci/run): any warning fails the build.
option(PDM_WERROR "Treat compiler warnings as errors" OFF)
if(PDM_WERROR)
  target_compile_options(pdm_build_flags INTERFACE -Werror)
endif()
if(PDM_SANITIZE)
  target_compile_options(pdm_build_flags INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(pdm_build_flags INTERFACE -fsanitize=address,undefined)
  # Every test (and the pdm processes it starts) reads the leak suppressions: only the
  # fontconfig cache that cairo's text layout leaves behind (tools/lsan.supp says why).
  set(PDM_SANITIZER_ENV
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/lsan.supp:print_suppressions=0")
endif()

# Shared libraries: symbols outside namespace pdm and the C API (fmt, Eigen, nlohmann-json and
# standard-library template code compiled into a library) stay local through a linker version
# script, and each library carries the SO version <major>.<minor> (0.x releases may break the
# ABI). The script works on the objects as compiled for the static libraries (both are -fPIC),
# so a shared build reuses the compiler cache of a static one.
set(PDM_EXPORTED_SYMBOLS_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/pdm_symbols.map")

# pdm_add_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...] [INSTALL])
# Creates target pdm_<name> with alias pdm::<name>; only <folder>/include is public. INSTALL puts
# the library and its headers into the install prefix as pdm::<name> of pdmkitConfig.cmake (the
# runtime: cmake/pdmkit_install.cmake). Static unless BUILD_SHARED_LIBS.
function(pdm_add_library name)
  cmake_parse_arguments(ARG "INSTALL" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(pdm_${name} ${ARG_SOURCES})
  add_library(pdm::${name} ALIAS pdm_${name})
  target_include_directories(pdm_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # The public headers use std::span and concepts: consumers need C++20 too.
  target_compile_features(pdm_${name} PUBLIC cxx_std_20)
  target_link_libraries(pdm_${name} PUBLIC ${ARG_PUBLIC_DEPS}
                        PRIVATE $<BUILD_INTERFACE:pdm_build_flags> ${ARG_PRIVATE_DEPS})
  set_target_properties(pdm_${name} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    EXPORT_NAME ${name}
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  if(BUILD_SHARED_LIBS)
    # Installed side by side: each library finds the others in its own folder.
    set_target_properties(pdm_${name} PROPERTIES INSTALL_RPATH "$ORIGIN")
    target_link_options(pdm_${name} PRIVATE
      "LINKER:--version-script=${PDM_EXPORTED_SYMBOLS_SCRIPT}" "LINKER:--no-undefined")
    set_property(TARGET pdm_${name} APPEND PROPERTY LINK_DEPENDS ${PDM_EXPORTED_SYMBOLS_SCRIPT})
  endif()
  if(ARG_INSTALL)
    install(TARGETS pdm_${name} EXPORT pdmkitTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
              NAMELINK_COMPONENT runtime
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT runtime)
    set_property(GLOBAL APPEND PROPERTY PDM_INSTALLED_LIBRARIES ${name})
  endif()
endfunction()

# pdm_add_test(<lib> SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest binary per library folder; CTest names read <lib>/<Suite>.<Test>. One label per
# binary (gtest_discover_tests cannot pass a list): `unit` by default, `slow` for the binaries the
# sanitizer run in CI leaves out (end-to-end runs of pdm, video encoding, Slurm).
function(pdm_add_test lib)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set(target ${lib}_tests)
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE pdm_build_flags pdm::testing ${ARG_DEPS} GTest::gmock)
  set(env "")
  if(PDM_SANITIZE)
    set(env ENVIRONMENT "${PDM_SANITIZER_ENV}")
  endif()
  gtest_discover_tests(${target}
    TEST_PREFIX "${lib}/"
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} ${env}
    DISCOVERY_TIMEOUT 60)
endfunction()

# Source checks CI runs (tools/ci-checks.sh): `cmake --build <dir> --target check-format` and
# `--target clang-tidy` (over this build tree's compile_commands.json).
add_custom_target(check-format
  COMMAND ${PROJECT_SOURCE_DIR}/tools/check-format.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "clang-format 14 check against .clang-format"
  VERBATIM)
add_custom_target(clang-tidy
  COMMAND ${PROJECT_SOURCE_DIR}/tools/clang-tidy.sh --build-dir ${PROJECT_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "clang-tidy (.clang-tidy) over the library, program and test sources"
  VERBATIM)

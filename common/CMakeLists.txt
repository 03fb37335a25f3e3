# common: the small pieces every library needs — errors that name their source, atomic file
# writes, SHA-256, CSV reading, number formatting, progress output, provenance, seeded random
# draws, statistics (Student's t from Boost.Math, medians, quantiles), the motion-parameter table,
# the TOML reader every TOML input format uses (toml++, header-only) and a small worker pool that
# never spin-waits.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math (libboost-math-dev)
find_package(tomlplusplus REQUIRED)
# toml++ is used header-only (TOML_HEADER_ONLY, its default) so that its parser is compiled, and
# instrumented, with our own code; the imported target would force the shared library.
get_target_property(PDM_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)

configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
pdm_add_library(common
  SOURCES src/error.cpp src/files.cpp src/motion_parameters.cpp src/parallel.cpp src/sha256.cpp src/csv.cpp src/text.cpp src/progress.cpp src/stats.cpp
          src/toml.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  PUBLIC_DEPS fmt::fmt
  PRIVATE_DEPS OpenSSL::Crypto Threads::Threads $<BUILD_INTERFACE:Boost::headers>  # header-only
  INSTALL)
# pdm/common/toml.h includes toml++: the libraries that read TOML get its headers from here.
target_include_directories(pdm_common SYSTEM PUBLIC $<BUILD_INTERFACE:${PDM_TOMLPP_INCLUDE}>)

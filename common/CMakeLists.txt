# common: the small pieces every library needs — errors that name their source, atomic file
# writes, SHA-256, CSV reading, number formatting, progress output, provenance, seeded random
# draws, statistics (Student's t from Boost.Math, medians, quantiles), the motion-parameter table
# and a small worker pool that never spin-waits.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math (libboost-math-dev)

configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
pdm_add_library(common
  SOURCES src/error.cpp src/files.cpp src/motion_parameters.cpp src/parallel.cpp src/sha256.cpp src/csv.cpp src/text.cpp src/progress.cpp src/stats.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  PUBLIC_DEPS fmt::fmt
  PRIVATE_DEPS OpenSSL::Crypto Threads::Threads $<BUILD_INTERFACE:Boost::headers>  # header-only
  INSTALL)

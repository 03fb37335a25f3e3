# study: stimulus-set design (manifest), study plan, imports of rating exports, per-video labels,
# the study database (SQLite), the live study server. May use common, scenarios, sim, SQLite3,
# nlohmann-json, toml++, cpp-httplib.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)
# cpp-httplib: Debian builds it as a shared library (libcpp-httplib.so, with TLS, zlib and brotli
# enabled); its pkg-config file carries the matching CPPHTTPLIB_* definitions, which must agree
# with the library's for the class layouts to match.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PDM_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
# toml++ header-only, as in scenarios/ (the imported target would pull in the shared library).
get_target_property(PDM_STUDY_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)

pdm_add_library(study
  SOURCES
    src/design.cpp
    src/exclusions.cpp
    src/export_reader.cpp
    src/import.cpp
    src/labels.cpp
    src/manifest.cpp
    src/mturk.cpp
    src/plan.cpp
    src/progress.cpp
    src/server_http.cpp
    src/server_service.cpp
    src/server_store.cpp
    src/site.cpp
    src/site_mturk.cpp
    src/sqlite_db.cpp
    src/study_db.cpp
    src/text_encoding.cpp
  PUBLIC_DEPS pdm::common
  PRIVATE_DEPS nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads PkgConfig::PDM_HTTPLIB)
target_include_directories(pdm_study SYSTEM PRIVATE ${PDM_STUDY_TOMLPP_INCLUDE})
# The site generator finds web/ (page sources, node_modules) beside the source tree by default.
set_source_files_properties(src/site.cpp PROPERTIES
  COMPILE_DEFINITIONS "PDM_WEB_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/web\"")

# study: stimulus-set design (manifest), study plan, imports of rating exports, per-video labels,
# the study database (SQLite). May use common, scenarios, sim, SQLite3, nlohmann-json.
# The study site (site*.cpp, web engineer) adds its sources to the list below.
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
# toml++ header-only, as in scenarios/ (the imported target would pull in the shared library).
get_target_property(PDM_STUDY_TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)

pdm_add_library(study
  SOURCES
    src/design.cpp
    src/export_reader.cpp
    src/import.cpp
    src/labels.cpp
    src/manifest.cpp
    src/mturk.cpp
    src/plan.cpp
    src/site.cpp
    src/site_mturk.cpp
    src/sqlite_db.cpp
    src/study_db.cpp
    src/text_encoding.cpp
  PUBLIC_DEPS pdm::common
  PRIVATE_DEPS nlohmann_json::nlohmann_json SQLite::SQLite3)
target_include_directories(pdm_study SYSTEM PRIVATE ${PDM_STUDY_TOMLPP_INCLUDE})
# The site generator finds web/ (page sources, node_modules) beside the source tree by default.
set_source_files_properties(src/site.cpp PROPERTIES
  COMPILE_DEFINITIONS "PDM_WEB_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/web\"")

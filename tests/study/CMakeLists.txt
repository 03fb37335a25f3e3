find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
pdm_add_test(study
  SOURCES design_test.cpp plan_test.cpp import_test.cpp labels_test.cpp mturk_test.cpp
  DEPS pdm::study nlohmann_json::nlohmann_json SQLite::SQLite3)

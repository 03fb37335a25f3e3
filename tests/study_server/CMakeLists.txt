# The study server (pdm study serve): the request handler in-process, exclusion rules and the
# participant list, and real server processes on 127.0.0.1 (load, SIGKILL, hostile sockets).
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
pdm_add_test(study_server
  SOURCES service_test.cpp rules_test.cpp process_test.cpp
  DEPS pdm::study nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads
    PkgConfig::PDM_HTTPLIB
  TIMEOUT 400)
# The process tests run the pdm binary.
add_dependencies(study_server_tests pdm)

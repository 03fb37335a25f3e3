# The study site: the generator's unit tests (GoogleTest) and the browser test of the generated
# site (web/tests, node's test runner driving Debian's Chromium with playwright-core).
find_package(nlohmann_json 3.11 REQUIRED)
pdm_add_test(study_site
  SOURCES site_test.cpp
  DEPS pdm::study nlohmann_json::nlohmann_json)

find_program(PDM_NODE_EXECUTABLE node)
if(PDM_NODE_EXECUTABLE)
  # Builds sites with the real `pdm study site`, so the test needs the pdm binary of this build.
  add_test(NAME study_site/browser
    COMMAND ${PDM_NODE_EXECUTABLE} --test tests/
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  set_tests_properties(study_site/browser PROPERTIES
    LABELS browser
    TIMEOUT 300
    ENVIRONMENT "PDM_BIN=$<TARGET_FILE:pdm>"
    # The suite skips itself (no Chromium, ffmpeg or node_modules); report that as skipped.
    SKIP_REGULAR_EXPRESSION "# SKIP")
else()
  message(STATUS "node not found: the study_site/browser test is not registered")
endif()

# The study site: the generator's unit tests (GoogleTest) and the browser test of the generated
# site (web/tests, node's test runner driving Debian's Chromium with playwright-core).
find_package(nlohmann_json 3.11 REQUIRED)
pdm_add_test(study_site
  SOURCES site_test.cpp
  DEPS pdm::study nlohmann_json::nlohmann_json)

# Always registered: tools/browser-test.sh skips (exit 77) when node, node_modules, Chromium or
# ffmpeg is missing, and fails instead when PDM_REQUIRE_BROWSER=1 (as in CI).
# Builds sites with the real `pdm study site`, so the test needs the pdm binary of this build.
add_test(NAME study_site/browser COMMAND ${PROJECT_SOURCE_DIR}/tools/browser-test.sh)
set_tests_properties(study_site/browser PROPERTIES
  LABELS "browser;slow"
  TIMEOUT 300
  ENVIRONMENT "PDM_BIN=$<TARGET_FILE:pdm>"
  SKIP_RETURN_CODE 77)

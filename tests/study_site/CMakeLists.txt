# The study site: the generator's unit tests (GoogleTest) and the browser tests of the generated
# site (web/tests, node's test runner driving Debian's Chromium with playwright-core): the static
# site (site.test.mjs) and the site served by `pdm study serve` with the acceptance run of the
# study server (server.test.mjs). Both fail, never skip, when node, Chromium, ffmpeg or
# web/node_modules are missing.
find_package(nlohmann_json 3.11 REQUIRED)
pdm_add_test(study_site
  SOURCES site_test.cpp
  DEPS pdm::study nlohmann_json::nlohmann_json)

find_program(PDM_NODE_EXECUTABLE node)
foreach(suite IN ITEMS browser:site served:server)
  string(REPLACE ":" ";" parts "${suite}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  if(PDM_NODE_EXECUTABLE)
    # Builds sites with the real `pdm study site` (and serves them with `pdm study serve`), so
    # the test needs the pdm binary of this build.
    add_test(NAME study_site/${name}
      COMMAND ${PDM_NODE_EXECUTABLE} --test tests/${file}.test.mjs
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  else()
    add_test(NAME study_site/${name} COMMAND ${CMAKE_COMMAND} -E false)
  endif()
  set_tests_properties(study_site/${name} PROPERTIES
    LABELS "browser;slow"
    TIMEOUT 400
    ENVIRONMENT "PDM_BIN=$<TARGET_FILE:pdm>")
endforeach()
if(NOT PDM_NODE_EXECUTABLE)
  message(WARNING "node not found: the study_site browser tests will fail (install nodejs)")
endif()

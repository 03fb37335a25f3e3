# cli: the `pdm` command, thin verbs over the libraries. Each verb lives in its own file and
# registers itself in main.cpp's table.
find_package(CLI11 REQUIRED)

# docs/cli.md, the command reference, is embedded at build time: every command's summary and
# details in --help come from its section there.
set(PDM_COMMAND_REFERENCE_FILE ${PROJECT_SOURCE_DIR}/docs/cli.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PDM_COMMAND_REFERENCE_FILE})
file(READ ${PDM_COMMAND_REFERENCE_FILE} PDM_COMMAND_REFERENCE)
configure_file(command_reference.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/command_reference.cpp @ONLY)

add_executable(pdm
  main.cpp
  command_help.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/command_reference.cpp
  # verbs (one file each; keep this list sorted)
  cluster.cpp
  fit.cpp
  identify.cpp
  model.cpp
  navigate.cpp
  options.cpp
  render.cpp
  reproduce.cpp
  simulate.cpp
  simulate_raters.cpp
  stimuli.cpp
  stimuli_build.cpp
  study.cpp
  study_power.cpp
  study_serve.cpp
  study_site.cpp
  vehicle.cpp
)
target_include_directories(pdm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pdm PRIVATE pdm_build_flags CLI11::CLI11 pdm::common)
target_link_libraries(pdm PRIVATE pdm::navigation)
target_link_libraries(pdm PRIVATE pdm::study)
target_link_libraries(pdm PRIVATE pdm::renderer pdm::scenarios)
target_link_libraries(pdm PRIVATE pdm::regression pdm::pipeline pdm::report pdm::study)
target_link_libraries(pdm PRIVATE pdm::identify)
target_link_libraries(pdm PRIVATE pdm::cluster)
target_link_libraries(pdm PRIVATE pdm::scenarios)
set_target_properties(pdm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS pdm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

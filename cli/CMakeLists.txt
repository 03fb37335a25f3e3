# cli: the `pdm` command, thin verbs over the libraries. Each verb lives in its own file and
# registers itself in main.cpp's table.
find_package(CLI11 REQUIRED)
add_executable(pdm
  main.cpp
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

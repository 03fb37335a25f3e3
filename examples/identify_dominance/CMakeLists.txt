# Reads a trajectory file, estimates every pedestrian's five motion parameters and dominance
# under the paper's model, prints a table. Only needs pdm::identify (it brings pdm::regression
# and pdm::common with it).
add_executable(identify_dominance main.cpp)
target_link_libraries(identify_dominance PRIVATE pdm::identify pdm_build_flags)
set_target_properties(identify_dominance PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/examples)

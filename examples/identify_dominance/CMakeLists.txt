# Reads a trajectory file, estimates every pedestrian's five motion parameters and dominance
# under the paper's model, prints a table. Only needs pdm::identify (it brings pdm::regression
# and pdm::common with it).
add_executable(identify_dominance main.cpp)
target_link_libraries(identify_dominance PRIVATE pdm::identify)
pdm_example(identify_dominance)

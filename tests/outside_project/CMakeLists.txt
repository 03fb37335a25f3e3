# A robot's own project: nothing of pdmkit's source tree, only an installed pdmkit found with
# find_package. tests/outside_project/run.sh configures it against the prefix of a PDM_RUNTIME_ONLY
# install (tests/CMakeLists.txt registers that as the CTest fixture "runtime_install").
cmake_minimum_required(VERSION 3.25)
project(pdmkit_outside_project LANGUAGES CXX)

find_package(pdmkit 0.1 REQUIRED COMPONENTS identify navigation)

# No CMAKE_CXX_STANDARD here: C++20 must come with pdm::identify's interface.
add_executable(robot_identify main.cpp)
target_compile_options(robot_identify PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(robot_identify PRIVATE pdm::identify pdm::navigation)

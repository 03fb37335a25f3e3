# A C program against an installed pdmkit (tests/capi/run.sh configures it against the
# runtime-only prefix): C only, pdm_c.h, the imported target pdm::capi.
cmake_minimum_required(VERSION 3.25)
project(pdmkit_c_program LANGUAGES C)
find_package(pdmkit 0.1 REQUIRED COMPONENTS capi)
add_executable(tracker_c tracker_c.c)
set_target_properties(tracker_c PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(tracker_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(tracker_c PRIVATE pdm::capi m)

# Small programs that use pdmkit's runtime from C++ (docs/runtime-api.md). They link the
# libraries' CMake targets exactly as a program in another project would.
add_subdirectory(identify_dominance)
add_subdirectory(complementary_robot)

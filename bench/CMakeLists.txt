# Benchmarks (Google Benchmark), one executable per library: bench/<lib>_bench.cpp.
find_package(benchmark REQUIRED)
function(pdm_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pdm_build_flags benchmark::benchmark ${ARG_DEPS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

pdm_add_bench(sim_bench SOURCES sim_bench.cpp DEPS pdm::sim)
pdm_add_bench(renderer_bench SOURCES renderer_bench.cpp DEPS pdm::renderer)
pdm_add_bench(identify_bench SOURCES identify_bench.cpp DEPS pdm::identify)
target_compile_definitions(identify_bench PRIVATE PDM_BENCH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

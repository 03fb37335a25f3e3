# libFuzzer targets (cmake --preset fuzz; clang-14). tools/fuzz.sh builds and runs each over its
# seed corpus in fuzz/corpus/<target>/. The parser libraries are instrumented for coverage
# (fuzzer-no-link) and sanitizers; each fuzz target links libFuzzer's main.
set(PDM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
foreach(lib pdm_common pdm_scenarios pdm_regression pdm_identify pdm_study)
  target_compile_options(${lib} PRIVATE ${PDM_FUZZ_FLAGS})
endforeach()

# pdm_add_fuzz_target(<name> <library>): fuzz/<name>.cpp linked with pdm::<library>.
function(pdm_add_fuzz_target name lib)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE pdm_build_flags pdm::${lib})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

pdm_add_fuzz_target(scenario_fuzz scenarios)         # scenario TOML files
pdm_add_fuzz_target(identify_import_fuzz identify)   # trajectories: ETH obsmat, frame-id-x-y, CSV
pdm_add_fuzz_target(study_import_fuzz study)         # MTurk batch results CSV, site export JSON
pdm_add_fuzz_target(model_file_fuzz regression)      # model files (every form), parameter lists
pdm_add_fuzz_target(study_server_fuzz study)         # study server requests (StudyService::handle, no sockets)
pdm_add_fuzz_target(tracker_observe_fuzz identify)  # the streaming Tracker: observe() frames and estimate() queries

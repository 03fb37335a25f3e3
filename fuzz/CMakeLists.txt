# libFuzzer targets (cmake --preset fuzz; clang-14). tools/fuzz.sh builds and runs them.
# The parser libraries are instrumented for coverage (fuzzer-no-link) and sanitizers; the
# fuzz target links libFuzzer's main.
set(PDM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
foreach(lib pdm_scenarios pdm_common)
  target_compile_options(${lib} PRIVATE ${PDM_FUZZ_FLAGS})
endforeach()

add_executable(scenario_fuzz scenario_fuzz.cpp)
target_compile_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(scenario_fuzz PRIVATE pdm_build_flags pdm::scenarios)
set_target_properties(scenario_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

# Trajectory importers (ETH obsmat, frame-id-x-y, CSV).
target_compile_options(pdm_identify PRIVATE ${PDM_FUZZ_FLAGS})
add_executable(identify_import_fuzz identify_import_fuzz.cpp)
target_compile_options(identify_import_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(identify_import_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(identify_import_fuzz PRIVATE pdm_build_flags pdm::identify)
set_target_properties(identify_import_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

# Study importers (MTurk batch results CSV, site export JSON).
target_compile_options(pdm_study PRIVATE ${PDM_FUZZ_FLAGS})
add_executable(study_import_fuzz study_import_fuzz.cpp)
target_compile_options(study_import_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(study_import_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(study_import_fuzz PRIVATE pdm_build_flags pdm::study)
set_target_properties(study_import_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

# PDM model files (model.json, every form).
target_compile_options(pdm_regression PRIVATE ${PDM_FUZZ_FLAGS})
add_executable(model_json_fuzz model_json_fuzz.cpp)
target_compile_options(model_json_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(model_json_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(model_json_fuzz PRIVATE pdm_build_flags pdm::regression)
set_target_properties(model_json_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

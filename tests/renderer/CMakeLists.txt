# Helper for the LP_NUM_THREADS determinism test (llvmpipe reads the variable once per process).
add_executable(renderer_frame_hash frame_hash_main.cpp)
target_link_libraries(renderer_frame_hash PRIVATE pdm_build_flags pdm::renderer)

pdm_add_test(renderer
  SOURCES character_test.cpp render_test.cpp video_test.cpp
  DEPS pdm::renderer
  TIMEOUT 300)
target_compile_definitions(renderer_tests PRIVATE
  PDM_FRAME_HASH_TOOL="$<TARGET_FILE:renderer_frame_hash>")
add_dependencies(renderer_tests renderer_frame_hash)

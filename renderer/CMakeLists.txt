# renderer: OSMesa offscreen rendering, assimp characters, compositing, MP4 encoding.
# May use: common, sim (Vec2 and Trajectory only), OSMesa, assimp, FFmpeg libs, Eigen.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PDM_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PDM_ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(PDM_FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

# The default character is made by the project: a generator program writes it into the build
# tree at build time (no binary asset is committed). See docs/renderer.md.
add_executable(pdm_make_character tools/make_character.cpp)
target_link_libraries(pdm_make_character PRIVATE pdm_build_flags nlohmann_json::nlohmann_json)
set(PDM_DEFAULT_CHARACTER_FILE ${CMAKE_CURRENT_BINARY_DIR}/assets/pdm_walker.glb)
add_custom_command(
  OUTPUT ${PDM_DEFAULT_CHARACTER_FILE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/assets
  COMMAND pdm_make_character ${PDM_DEFAULT_CHARACTER_FILE}
  DEPENDS pdm_make_character
  COMMENT "Generating the default character (pdm_walker.glb)"
  VERBATIM)
add_custom_target(pdm_default_character ALL DEPENDS ${PDM_DEFAULT_CHARACTER_FILE})

pdm_add_library(renderer
  SOURCES src/character.cpp src/animation.cpp src/renderer.cpp src/video.cpp
  PUBLIC_DEPS pdm::common pdm::sim
  PRIVATE_DEPS PkgConfig::PDM_OSMESA PkgConfig::PDM_ASSIMP PkgConfig::PDM_FFMPEG Eigen3::Eigen)
target_compile_definitions(pdm_renderer PRIVATE
  PDM_DEFAULT_CHARACTER="${PDM_DEFAULT_CHARACTER_FILE}")
add_dependencies(pdm_renderer pdm_default_character)

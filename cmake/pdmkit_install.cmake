# Installs the runtime as a CMake package: pdmkitConfig.cmake, its version file and the exported
# targets pdm::<library> of every library created with pdm_add_library(... INSTALL).
# find_package(pdmkit 0.1 REQUIRED COMPONENTS identify navigation) then works from a prefix.
include_guard(GLOBAL)
include(CMakePackageConfigHelpers)

set(PDM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/pdmkit CACHE STRING
    "Where pdmkitConfig.cmake is installed, relative to the prefix")
get_property(PDM_INSTALLED_LIBRARIES GLOBAL PROPERTY PDM_INSTALLED_LIBRARIES)

install(EXPORT pdmkitTargets NAMESPACE pdm:: DESTINATION ${PDM_INSTALL_CMAKEDIR}
        FILE pdmkitTargets.cmake COMPONENT runtime)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/pdmkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pdmkitConfig.cmake
  INSTALL_DESTINATION ${PDM_INSTALL_CMAKEDIR})
# 0.x: a new minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pdmkitConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pdmkitConfig.cmake ${PROJECT_BINARY_DIR}/pdmkitConfigVersion.cmake
        DESTINATION ${PDM_INSTALL_CMAKEDIR} COMPONENT runtime)

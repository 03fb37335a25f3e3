# python: the Python module `pdmkit` (pybind11 from Debian), pdmkit's runtime with NumPy arrays
# in and out (docs/python.md). May use: common, sim, regression, identify, navigation, pybind11,
# NumPy. Installed into <prefix>/${PDM_PYTHON_INSTALL_DIR} (top-level CMakeLists.txt);
# PYTHONPATH=<that folder> imports it.
# NO_EXTRAS: no link-time optimisation (the libraries are not built with it either).
pybind11_add_module(pdm_python MODULE NO_EXTRAS
  src/module.cpp src/model.cpp src/navigation.cpp src/world.cpp src/tracker.cpp)
set_target_properties(pdm_python PROPERTIES OUTPUT_NAME pdmkit CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(pdm_python PRIVATE pdm_build_flags pdm::identify pdm::navigation pdm::sim
                                         pdm::regression pdm::common Python::NumPy)

# Shared pdmkit libraries are found from the module's folder back to <prefix>/lib.
file(RELATIVE_PATH pdm_python_to_lib
     ${CMAKE_INSTALL_PREFIX}/${PDM_PYTHON_INSTALL_DIR} ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(pdm_python PROPERTIES INSTALL_RPATH "$ORIGIN/${pdm_python_to_lib}")
install(TARGETS pdm_python LIBRARY DESTINATION ${PDM_PYTHON_INSTALL_DIR} COMPONENT python)

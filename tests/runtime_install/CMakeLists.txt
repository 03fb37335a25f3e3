# The runtime as another project uses it: a PDM_RUNTIME_ONLY tree configured, built and installed
# into the build folder (fixture runtime_prefix), then, against that prefix only, a C++ project
# (tests/outside_project), the examples, a C program (tests/capi) and the Python module
# (tests/python, pytest). Each test fails, never skips, when something it needs is missing.
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(prefix ${work}/runtime/prefix)
if(NOT Python_EXECUTABLE)
  message(FATAL_ERROR "tests/runtime_install needs Python 3 with NumPy and pytest (tools/debian-packages.txt)")
endif()

add_test(NAME runtime_install/BuildAndInstallRuntimeOnly
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_runtime.sh ${PROJECT_SOURCE_DIR} ${work}/runtime
          ${Python_EXECUTABLE})
set_tests_properties(runtime_install/BuildAndInstallRuntimeOnly PROPERTIES
  FIXTURES_SETUP runtime_prefix LABELS install TIMEOUT 1800 RUN_SERIAL ON)

add_test(NAME runtime_install/OutsideProjectReproducesPdmIdentify
  COMMAND ${PROJECT_SOURCE_DIR}/tests/outside_project/run.sh ${PROJECT_SOURCE_DIR} ${prefix}
          ${work}/outside_project $<TARGET_FILE:pdm> ${PROJECT_SOURCE_DIR}/../shared)
add_test(NAME runtime_install/ExamplesBuildAgainstThePrefix
  COMMAND ${PROJECT_SOURCE_DIR}/tests/outside_project/examples.sh ${PROJECT_SOURCE_DIR} ${prefix}
          ${work}/examples)
add_test(NAME runtime_install/CProgramRunsTheTracker
  COMMAND ${PROJECT_SOURCE_DIR}/tests/capi/run.sh ${PROJECT_SOURCE_DIR} ${prefix} ${work}/capi)

# The module is found through PYTHONPATH only: the installed site folder of the prefix.
set(site ${prefix}/${PDM_PYTHON_INSTALL_DIR})
add_test(NAME runtime_install/PythonImportsFromThePrefix
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site}
          ${Python_EXECUTABLE} -c "import pdmkit; print(pdmkit.__file__, pdmkit.__version__)")
set_tests_properties(runtime_install/PythonImportsFromThePrefix PROPERTIES
  PASS_REGULAR_EXPRESSION "${site}/pdmkit")
add_executable(sim_reference ${PROJECT_SOURCE_DIR}/tests/python/sim_reference.cpp)
target_link_libraries(sim_reference PRIVATE pdm_build_flags pdm::sim)
add_test(NAME runtime_install/PythonTests
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site}
          PDM_SIM_REFERENCE=$<TARGET_FILE:sim_reference> PDM_BINARY=$<TARGET_FILE:pdm>
          PDM_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared
          ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)

set_tests_properties(runtime_install/OutsideProjectReproducesPdmIdentify
  runtime_install/ExamplesBuildAgainstThePrefix runtime_install/CProgramRunsTheTracker
  runtime_install/PythonImportsFromThePrefix runtime_install/PythonTests
  PROPERTIES FIXTURES_REQUIRED runtime_prefix LABELS install TIMEOUT 600)

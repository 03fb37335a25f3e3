<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- pdmkit's runtime as a colcon/ament package: a plain CMake package (build_type cmake).
     With the CMake argument -DPDM_RUNTIME_ONLY=ON colcon builds and installs only the runtime
     libraries, pdm_c.h and the Python module; ROS 2 packages then use find_package(pdmkit).
     docs/runtime-api.md, "Finding the targets". -->
<package format="3">
  <name>pdmkit</name>
  <version>0.1.0</version>
  <description>Pedestrian dominance (PDM) estimation from tracked people, the complementary robot and an RVO2-identical ORCA simulator: C++20 libraries, a C API and Python bindings.</description>
  <maintainer email="pdmkit@localhost">pdmkit maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>cmake</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_depend>fmt</build_depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <build_depend>libssl-dev</build_depend>
  <build_depend>tomlplusplus</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>
  <build_depend>python3-numpy</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>

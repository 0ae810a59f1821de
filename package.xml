<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pcl_ipd</name>
  <version>0.1.0</version>
  <description>
    Improved intrinsic-property-driven (IPD) region-growing triangulation of unorganized point
    clouds (Long, Zhao et al., MINES 2009) as a PCL MeshConstruction: a consistently oriented,
    manifold triangle mesh from points alone, with a reconstruction CLI.
  </description>
  <maintainer email="dev@pcl-ipd.invalid">pcl_ipd developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <!-- PCL brings FLANN; VTK is needed by pcl_ipd_viewer only. -->
  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <depend>libvtk</depend>
  <!-- The Python package (python/): bindings built with pybind11, NumPy arrays in and out. -->
  <build_depend>pybind11-dev</build_depend>
  <depend>python3-numpy</depend>

  <test_depend>gtest</test_depend>
  <test_depend>python3</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>

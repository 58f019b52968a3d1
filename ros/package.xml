<?xml version="1.0"?>
<!-- The package of pcl_consensus/MeshNodelet (see ros/CMakeLists.txt for how pluginlib finds it). -->
<package format="2">
  <name>pcl_consensus</name>
  <version>0.1.0</version>
  <description>Consensus meshing of point clouds: node, nodelet and bag converter.</description>
  <maintainer email="noreply@example.org">pcl_consensus</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>sensor_msgs</depend>
  <depend>pcl_msgs</depend>
  <depend>shape_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_msgs</depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>

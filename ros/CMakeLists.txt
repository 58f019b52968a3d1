# pcl_consensus_ros: the ROS 1 node, nodelet and bag converter (docs/notes/ros-node.md).
# Debian 12 ships ROS 1 as plain libraries: roscpp's pkg-config file resolves, but
# nodelet's and rosbag_storage's name a pluginlib.pc that Debian does not ship, so those
# are found as plain libraries. The caller (top CMakeLists.txt) sets
# PCL_CONSENSUS_ROS_FOUND from what is found here.
find_package(PkgConfig QUIET)
set(PCL_CONSENSUS_ROS_FOUND FALSE PARENT_SCOPE)
if(NOT PKG_CONFIG_FOUND)
  message(STATUS "pkg-config not found: the ROS node is not built")
  return()
endif()
pkg_check_modules(PCL_CONSENSUS_ROSCPP QUIET IMPORTED_TARGET roscpp roscpp_serialization rostime)
find_path(PCL_CONSENSUS_ROS_MSGS_DIR NAMES pcl_msgs/PolygonMesh.h shape_msgs/Mesh.h
          visualization_msgs/Marker.h sensor_msgs/PointCloud2.h)
find_path(PCL_CONSENSUS_NODELET_INCLUDE NAMES nodelet/nodelet.h)
find_path(PCL_CONSENSUS_ROSBAG_INCLUDE NAMES rosbag/bag.h)
find_library(PCL_CONSENSUS_NODELET_LIB nodeletlib)
find_library(PCL_CONSENSUS_ROSBAG_STORAGE_LIB rosbag_storage)
find_library(PCL_CONSENSUS_CONSOLE_BRIDGE_LIB console_bridge)
# Debian's pluginlib and class_loader are the ament-based ones (pluginlib 5, shared with
# ROS 2), nested one level: /usr/include/pluginlib/pluginlib/..., likewise class_loader,
# rcpputils, rcutils, ament_index_cpp; rosbag_storage's headers include them.
set(PCL_CONSENSUS_ROS_NESTED_INCLUDES "")
set(PCL_CONSENSUS_ROS_NESTED_LIBS "")
set(PCL_CONSENSUS_ROS_MISSING "")
foreach(part pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(PCL_CONSENSUS_${part}_INCLUDE NAMES ${part} PATH_SUFFIXES ${part} NO_DEFAULT_PATH
            PATHS /usr/include /usr/local/include)
  if(NOT PCL_CONSENSUS_${part}_INCLUDE)
    list(APPEND PCL_CONSENSUS_ROS_MISSING ${part})
  endif()
  list(APPEND PCL_CONSENSUS_ROS_NESTED_INCLUDES ${PCL_CONSENSUS_${part}_INCLUDE})
  if(NOT part STREQUAL "pluginlib")
    find_library(PCL_CONSENSUS_${part}_LIB ${part})
    if(NOT PCL_CONSENSUS_${part}_LIB)
      list(APPEND PCL_CONSENSUS_ROS_MISSING lib${part})
    endif()
    list(APPEND PCL_CONSENSUS_ROS_NESTED_LIBS ${PCL_CONSENSUS_${part}_LIB})
  endif()
endforeach()
if(NOT PCL_CONSENSUS_ROSCPP_FOUND OR NOT PCL_CONSENSUS_ROS_MSGS_DIR
   OR NOT PCL_CONSENSUS_NODELET_INCLUDE OR NOT PCL_CONSENSUS_ROSBAG_INCLUDE
   OR NOT PCL_CONSENSUS_NODELET_LIB OR NOT PCL_CONSENSUS_ROSBAG_STORAGE_LIB
   OR PCL_CONSENSUS_ROS_MISSING)
  message(STATUS "ROS 1 (roscpp, nodelet, rosbag_storage, sensor/shape/visualization/pcl "
                 "msgs) not found: the ROS node is not built (docs/notes/ros-node.md) "
                 "${PCL_CONSENSUS_ROS_MISSING}")
  return()
endif()
message(STATUS "ROS 1 found: building pcl_consensus_mesh_node, MeshNodelet, pcl_consensus_bag")
set(PCL_CONSENSUS_ROS_FOUND TRUE PARENT_SCOPE)

# The nodelet is found by Debian's pluginlib through the ament index of a prefix on
# AMENT_PREFIX_PATH: <prefix>/share/ament_index/resource_index/{packages,
# nodelet__pluginlib__plugin}/pcl_consensus, the latter naming
# share/pcl_consensus/nodelet_plugins.xml, and the library in <prefix>/lib. The build tree
# gets such a prefix (build/ros/prefix) so that AMENT_PREFIX_PATH=build/ros/prefix:/usr
# loads pcl_consensus/MeshNodelet before installing.
set(PCL_CONSENSUS_ROS_PREFIX ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(PCL_CONSENSUS_ROS_PREFIX ${PCL_CONSENSUS_ROS_PREFIX} PARENT_SCOPE)
set(index ${PCL_CONSENSUS_ROS_PREFIX}/share/ament_index/resource_index)
file(WRITE ${index}/packages/pcl_consensus "")
file(WRITE ${index}/nodelet__pluginlib__plugin/pcl_consensus
     "share/pcl_consensus/nodelet_plugins.xml\n")
configure_file(package.xml ${PCL_CONSENSUS_ROS_PREFIX}/share/pcl_consensus/package.xml
               COPYONLY)
configure_file(nodelet_plugins.xml
               ${PCL_CONSENSUS_ROS_PREFIX}/share/pcl_consensus/nodelet_plugins.xml COPYONLY)

add_library(pcl_consensus_ros STATIC src/point_cloud2.cpp src/mesh_messages.cpp
            src/parameters.cpp src/latest_cloud_worker.cpp src/cloud_mesher.cpp
            src/mesh_node.cpp src/mesh_bag.cpp)
target_include_directories(pcl_consensus_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(pcl_consensus_ros SYSTEM PUBLIC ${PCL_CONSENSUS_ROS_MSGS_DIR}
                           ${PCL_CONSENSUS_NODELET_INCLUDE} ${PCL_CONSENSUS_ROSBAG_INCLUDE}
                           ${PCL_CONSENSUS_ROS_NESTED_INCLUDES})
find_package(Threads REQUIRED)
target_link_libraries(pcl_consensus_ros PUBLIC pcl_consensus PkgConfig::PCL_CONSENSUS_ROSCPP
                      ${PCL_CONSENSUS_ROSBAG_STORAGE_LIB} ${PCL_CONSENSUS_ROS_NESTED_LIBS}
                      ${PCL_CONSENSUS_CONSOLE_BRIDGE_LIB} Threads::Threads)
pcl_consensus_set_warnings(pcl_consensus_ros)

add_executable(pcl_consensus_mesh_node src/mesh_node_main.cpp)
target_link_libraries(pcl_consensus_mesh_node PRIVATE pcl_consensus_ros)
pcl_consensus_set_warnings(pcl_consensus_mesh_node)

add_executable(pcl_consensus_bag src/pcl_consensus_bag.cpp)
target_link_libraries(pcl_consensus_bag PRIVATE pcl_consensus_ros)
pcl_consensus_set_warnings(pcl_consensus_bag)

add_library(pcl_consensus_nodelet SHARED src/mesh_nodelet.cpp)
target_link_libraries(pcl_consensus_nodelet PRIVATE pcl_consensus_ros
                      ${PCL_CONSENSUS_NODELET_LIB})
set_target_properties(pcl_consensus_nodelet PROPERTIES
                      LIBRARY_OUTPUT_DIRECTORY ${PCL_CONSENSUS_ROS_PREFIX}/lib)
pcl_consensus_set_warnings(pcl_consensus_nodelet)

include(GNUInstallDirs)
install(TARGETS pcl_consensus_mesh_node pcl_consensus_bag RUNTIME
        DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS pcl_consensus_nodelet LIBRARY DESTINATION lib) # where pluginlib looks
install(FILES package.xml nodelet_plugins.xml DESTINATION share/pcl_consensus)
install(DIRECTORY ${index}/ DESTINATION share/ament_index/resource_index)


# `pcl_consensus_mesh --bag IN.bag --topic /cloud OUT.bag` dispatches to the bag converter
# (runMeshBag, the same code as pcl_consensus_bag): a hook of a few lines in the app,
# active only in builds with ROS, so the app links ROS only then.
if(TARGET pcl_consensus_mesh)
  target_link_libraries(pcl_consensus_mesh PRIVATE pcl_consensus_ros)
  target_compile_definitions(pcl_consensus_mesh PRIVATE PCL_CONSENSUS_HAVE_ROS)
endif()

if(PCL_CONSENSUS_BUILD_TESTS)
  add_subdirectory(test)
endif()

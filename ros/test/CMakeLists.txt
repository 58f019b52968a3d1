# Tests of the ROS part (registered only when ROS 1 is found, see ../CMakeLists.txt).
find_package(GTest 1.12 REQUIRED) # imported targets are per directory
pcl_consensus_add_test(test_ros_conversions LABELS ros)
target_link_libraries(test_ros_conversions PRIVATE pcl_consensus_ros)
target_include_directories(test_ros_conversions PRIVATE ${PROJECT_SOURCE_DIR}/test)

# The live client: run by ros_live.py against a rosmaster it starts (not a ctest entry of
# its own, it needs the master and the node).
add_executable(test_ros_live test_ros_live.cpp)
target_link_libraries(test_ros_live PRIVATE pcl_consensus_ros GTest::gtest)
target_compile_definitions(test_ros_live PRIVATE
  PCL_CONSENSUS_TEST_DATA_DIR="${PCL_CONSENSUS_TEST_DATA_DIR}")
pcl_consensus_set_warnings(test_ros_live)

# The node's rate on a played stream (benchmark, no ctest entry): node_rate.py runs it.
add_executable(bench_node_stream bench_node_stream.cpp)
target_link_libraries(bench_node_stream PRIVATE pcl_consensus_ros)
pcl_consensus_set_warnings(bench_node_stream)

if(PCL_CONSENSUS_PYTHON3)
  set(mesh_app_arg "")
  if(TARGET pcl_consensus_mesh) # its --bag hook (../CMakeLists.txt)
    set(mesh_app_arg --mesh-app $<TARGET_FILE:pcl_consensus_mesh>)
  endif()
  add_test(NAME ros_bag_roundtrip
    COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/bag_roundtrip.py
            --bag-app $<TARGET_FILE:pcl_consensus_bag>
            ${mesh_app_arg}
            --work ${CMAKE_CURRENT_BINARY_DIR}/bag_work)
  set_tests_properties(ros_bag_roundtrip PROPERTIES TIMEOUT 600 LABELS ros)
  add_test(NAME ros_live
    COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/ros_live.py
            --node $<TARGET_FILE:pcl_consensus_mesh_node>
            --client $<TARGET_FILE:test_ros_live>
            --work ${CMAKE_CURRENT_BINARY_DIR}/live_work)
  set_tests_properties(ros_live PROPERTIES TIMEOUT 1800 LABELS "ros;data"
    SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
endif()

# The same client against pcl_consensus/MeshNodelet in a nodelet manager (Debian's
# libnodeletlib-tools), loaded through the build tree's ament index prefix.
find_program(PCL_CONSENSUS_NODELET_BIN nodelet PATHS /usr/lib/nodelet NO_DEFAULT_PATH)
if(PCL_CONSENSUS_PYTHON3 AND PCL_CONSENSUS_NODELET_BIN)
  add_test(NAME ros_live_nodelet
    COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/ros_live.py
            --node $<TARGET_FILE:pcl_consensus_mesh_node>
            --client $<TARGET_FILE:test_ros_live>
            --nodelet ${PCL_CONSENSUS_NODELET_BIN} --prefix ${PCL_CONSENSUS_ROS_PREFIX}
            --work ${CMAKE_CURRENT_BINARY_DIR}/live_nodelet_work)
  set_tests_properties(ros_live_nodelet PROPERTIES TIMEOUT 1800 LABELS "ros;data"
    SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  # the test loads the plugin library from the prefix: build it with the tests
  add_dependencies(test_ros_live pcl_consensus_nodelet)
else()
  message(STATUS "nodelet manager (libnodeletlib-tools) not found: no ros_live_nodelet test")
endif()

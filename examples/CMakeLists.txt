# One small program per public class.
function(pcl_consensus_add_example name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus)
  pcl_consensus_set_warnings(${name})
endfunction()

pcl_consensus_add_example(example_consensus_reconstruction)
pcl_consensus_add_example(example_generate_big_cloud)
pcl_consensus_add_example(example_generate_variable_density_cloud)
pcl_consensus_add_example(example_generate_orientation_scenes)

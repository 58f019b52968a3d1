# Thin command-line tools over the library; each installs to bin/.
function(pcl_consensus_add_app name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus)
  pcl_consensus_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

pcl_consensus_add_app(pcl_consensus_report)

pcl_consensus_add_app(pcl_consensus_mesh)
target_sources(pcl_consensus_mesh PRIVATE mesh_app_options.cpp mesh_app_from_meshes.cpp)

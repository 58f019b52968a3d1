# Thin command-line tools over the library; each installs to bin/.
function(pcl_consensus_add_app name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus)
  pcl_consensus_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

pcl_consensus_add_app(pcl_consensus_report)

pcl_consensus_add_app(pcl_consensus_mesh)
target_sources(pcl_consensus_mesh PRIVATE mesh_app_options.cpp mesh_app_output.cpp)

# pcl_consensus_render: PNG pictures of meshes (README images) with VTK offscreen. Built
# only when VTK's rendering modules are there (PCL's VTK usually brings them); the mesh
# app itself never links VTK rendering.
find_package(VTK QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType IOPLY
             IOImage)
if(VTK_FOUND)
  add_executable(pcl_consensus_render pcl_consensus_render.cpp)
  target_link_libraries(pcl_consensus_render PRIVATE VTK::RenderingCore
                        VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::IOPLY VTK::IOImage)
  # The renderer links VTK only; it reads the generated version.h for --version.
  target_include_directories(pcl_consensus_render PRIVATE ${PROJECT_BINARY_DIR}/include)
  vtk_module_autoinit(TARGETS pcl_consensus_render MODULES VTK::RenderingOpenGL2
                      VTK::RenderingFreeType)
  pcl_consensus_set_warnings(pcl_consensus_render)
  install(TARGETS pcl_consensus_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "VTK rendering modules not found: pcl_consensus_render is not built")
endif()

# pcl_consensus_mesh_mpi: pcl_consensus_mesh --method tiled over MPI ranks (mpirun -np N),
# built when MPI is found (pcl_consensus_mpi, top CMakeLists.txt).
if(TARGET pcl_consensus_mpi)
  add_executable(pcl_consensus_mesh_mpi pcl_consensus_mesh_mpi.cpp mesh_app_options.cpp
                                      mesh_app_output.cpp)
  target_link_libraries(pcl_consensus_mesh_mpi PRIVATE pcl_consensus_mpi)
  pcl_consensus_set_warnings(pcl_consensus_mesh_mpi)
  install(TARGETS pcl_consensus_mesh_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

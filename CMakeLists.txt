cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: VTK's config (pulled in by PCL) looks for MPI::MPI_C (docs/design.md §11).
project(pcl_consensus VERSION 0.2.0 LANGUAGES C CXX)

option(PCL_CONSENSUS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PCL_CONSENSUS_BUILD_APPS "Build the command-line applications" ON)
option(PCL_CONSENSUS_BUILD_EXAMPLES "Build the example programs" ON)
option(PCL_CONSENSUS_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(PCL_CONSENSUS_BUILD_MPI "Build pcl_consensus_mpi and pcl_consensus_mesh_mpi when MPI is found" ON)
option(PCL_CONSENSUS_BUILD_ROS "Build the ROS 1 node, nodelet and bag converter when ROS is found" ON)
option(PCL_CONSENSUS_BUILD_PYTHON "Build the Python module pcl_consensus when pybind11 and the Python headers are found" ON)
option(PCL_CONSENSUS_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(PCL_CONSENSUS_UNITY_BUILD
       "Compile the library as a few large translation units (a cold build about 40% faster, an edit-rebuild slower; CI uses it)"
       OFF)
option(PCL_CONSENSUS_SIMD
       "Use the SSE2 kernels where the target has SSE2 (OFF: the scalar kernels everywhere; the same meshes byte for byte)"
       ON)
set(PCL_CONSENSUS_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Results must not depend on the platform: no floating-point contraction anywhere in the
# project (GCC in GNU mode fuses a*b+c into one FMA by default where the target has FMA:
# aarch64, x86-64 with -march=haswell; the fused result rounds once, so the meshes would
# differ from those of the x86-64 baseline). On baseline x86-64 this changes no code.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-ffp-contract=off)
endif()
# SIMD kernels (src/samplers/simd_config.h, docs/platforms.md): PCL_CONSENSUS_SIMD=OFF keeps
# the SSE2 kernels compiled (the kernel tests compare them) but the library calls the
# scalar ones. Project-wide so that the tests see what the library sees.
if(NOT PCL_CONSENSUS_SIMD)
  add_compile_definitions(PCL_CONSENSUS_NO_SIMD)
endif()
if(NOT PCL_CONSENSUS_SIMD)
  set(_pcl_consensus_simd "off (PCL_CONSENSUS_SIMD=OFF): scalar kernels")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i[3-6]86|x86)$")
  set(_pcl_consensus_simd "SSE2 kernels (where the compiler targets SSE2)")
else()
  set(_pcl_consensus_simd "scalar kernels (no SIMD kernels for ${CMAKE_SYSTEM_PROCESSOR})")
endif()
message(STATUS "pcl_consensus SIMD: ${_pcl_consensus_simd}")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PclConsensusHelpers)
include(PclConsensusPublicHeaders)
pcl_consensus_enable_ccache()

find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree octree features surface io)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(FLANN QUIET) # PCL's config already locates FLANN for kdtree; this is informative only
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# ---------------------------------------------------------------- library
# src/ is grouped by layer (docs/design.md §2): core (indices only) <- samplers <-
# reconstruction <- tiling <- pipeline; io and report stand beside them.
set(PCL_CONSENSUS_SOURCES
    src/core/triangle.cpp
    src/core/triangle_votes.cpp
    src/core/geometry.cpp
    src/core/triangle_clash_filter.cpp
    src/core/manifold_builder.cpp
    src/core/consensus_extractor.cpp
    src/samplers/mesh_sampler.cpp
    src/core/hole_triangulation.cpp
    src/core/hole_boundary.cpp
    src/core/hole_patch.cpp
    src/core/hole_filler.cpp
    src/samplers/ball_pivoting_index.cpp
    src/samplers/ball_pivoting.cpp
    src/samplers/ball_pivoting_sampler.cpp
    src/samplers/neighbour_graph.cpp
    src/samplers/exponential_map.cpp
    src/samplers/delaunay_2d.cpp
    src/samplers/tangent_delaunay_core.cpp
    src/samplers/tangent_delaunay_sampler.cpp
    src/samplers/reconstruction_sampler.cpp
    src/samplers/mesh_matching.cpp
    src/samplers/organized_grid_sampler.cpp
    src/reconstruction/consensus_reconstruction.cpp
    src/tiling/tiling.cpp
    src/tiling/seam_zipper.cpp
    src/tiling/tiled_consensus_reconstruction.cpp
    src/tiling/tile_executor.cpp
    src/io/atomic_file.cpp
    src/io/cloud_io.cpp
    src/io/packed_points.cpp
    src/io/read_pcd.cpp
    src/io/read_ply.cpp
    src/io/read_text_formats.cpp
    src/io/read_vtk.cpp
    src/pipeline/normal_orientation.cpp
    src/pipeline/global_orientation.cpp
    src/pipeline/duplicate_points.cpp
    src/pipeline/outlier_points.cpp
    src/pipeline/denoise.cpp
    src/pipeline/depth_denoise.cpp
    src/pipeline/lattice_normals.cpp
    src/pipeline/mls_projection.cpp
    src/pipeline/face_values.cpp
    src/pipeline/layer_detection.cpp
    src/pipeline/pipeline_options.cpp
    src/pipeline/pipeline.cpp
    src/report/mesh_report.cpp
    src/report/mesh_roughness.cpp
    src/pipeline/pipeline_report.cpp)

add_library(pcl_consensus ${PCL_CONSENSUS_SOURCES})
add_library(pcl_consensus::pcl_consensus ALIAS pcl_consensus)
# Generated public headers: the version (from project() above, the one place) and the
# export macro PCL_CONSENSUS_EXPORTS.
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/pcl_consensus/version.h @ONLY)
include(GenerateExportHeader)
generate_export_header(pcl_consensus EXPORT_MACRO_NAME PCL_CONSENSUS_EXPORTS
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/pcl_consensus/export.h)
set(PCL_CONSENSUS_GENERATED_HEADERS ${PROJECT_BINARY_DIR}/include/pcl_consensus/version.h
                                    ${PROJECT_BINARY_DIR}/include/pcl_consensus/export.h)
target_include_directories(pcl_consensus PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Internal headers (src/<layer>/x.h, included as "<layer>/x.h"): the library's own, and
# the in-tree tests', benchmarks' and fuzzers' (pcl_consensus_internal); never installed.
target_include_directories(pcl_consensus PRIVATE ${PROJECT_SOURCE_DIR}/src)
add_library(pcl_consensus_internal INTERFACE)
target_include_directories(pcl_consensus_internal INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pcl_consensus_internal INTERFACE pcl_consensus)
target_include_directories(pcl_consensus SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_include_directories(pcl_consensus PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(pcl_consensus PUBLIC ${PCL_DEFINITIONS})
target_link_libraries(pcl_consensus PUBLIC ${PCL_LIBRARIES} Eigen3::Eigen OpenMP::OpenMP_CXX)
pcl_consensus_set_warnings(pcl_consensus)
pcl_consensus_apply_sanitizers(pcl_consensus)
set_target_properties(pcl_consensus PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
if(PCL_CONSENSUS_UNITY_BUILD)
  # Each batch instantiates and optimises the PCL templates it shares (kd-trees, clouds) once
  # instead of once per file. Names in anonymous namespaces must be unique across src/.
  set_target_properties(pcl_consensus PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()

# ---------------------------------------------------------------- MPI (optional)
# The tiled reconstruction over MPI ranks (MpiTileExecutor, pcl_consensus_mesh_mpi): its
# own small library, so that the core never links MPI. Without MPI it is not built.
if(PCL_CONSENSUS_BUILD_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(PCL_CONSENSUS_BUILD_MPI AND MPI_CXX_FOUND)
  include(GNUInstallDirs)
  add_library(pcl_consensus_mpi src/tiling/mpi_tile_executor.cpp)
  add_library(pcl_consensus::pcl_consensus_mpi ALIAS pcl_consensus_mpi)
  target_link_libraries(pcl_consensus_mpi PUBLIC pcl_consensus MPI::MPI_CXX)
  pcl_consensus_set_warnings(pcl_consensus_mpi)
  pcl_consensus_apply_sanitizers(pcl_consensus_mpi)
  set_target_properties(pcl_consensus_mpi PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
  install(TARGETS pcl_consensus_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${PCL_CONSENSUS_MPI_PUBLIC_HEADERS}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_consensus)
else()
  message(STATUS "MPI (C++) not found or PCL_CONSENSUS_BUILD_MPI off: pcl_consensus_mpi and "
                 "pcl_consensus_mesh_mpi are not built")
endif()

# ---------------------------------------------------------------- parts
if(PCL_CONSENSUS_BUILD_APPS AND EXISTS ${PROJECT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()
if(PCL_CONSENSUS_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(PCL_CONSENSUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(PCL_CONSENSUS_BUILD_ROS)
  add_subdirectory(ros) # optional: a STATUS message and nothing built without ROS 1
endif()
if(PCL_CONSENSUS_BUILD_PYTHON)
  add_subdirectory(python) # optional: a STATUS message and nothing built without pybind11
endif()
if(PCL_CONSENSUS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(PCL_CONSENSUS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------- API reference (optional)
include(PclConsensusDoc) # the `doc` target: Doxygen over the public headers, warnings fail it

# ---------------------------------------------------------------- install
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(PCL_CONSENSUS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_consensus)
install(TARGETS pcl_consensus EXPORT pcl_consensusTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PCL_CONSENSUS_PUBLIC_HEADERS} ${PCL_CONSENSUS_GENERATED_HEADERS}
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_consensus)
install(EXPORT pcl_consensusTargets NAMESPACE pcl_consensus:: DESTINATION ${PCL_CONSENSUS_CMAKE_DIR})
configure_package_config_file(cmake/pcl_consensusConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pcl_consensusConfig.cmake
  INSTALL_DESTINATION ${PCL_CONSENSUS_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pcl_consensusConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pcl_consensusConfig.cmake
  ${PROJECT_BINARY_DIR}/pcl_consensusConfigVersion.cmake
  DESTINATION ${PCL_CONSENSUS_CMAKE_DIR})

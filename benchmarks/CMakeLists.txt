# Google Benchmark programs (never tests: timings live here, not in ctest).
find_package(benchmark REQUIRED)

function(pcl_consensus_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus_internal benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    PCL_CONSENSUS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  pcl_consensus_set_warnings(${name})
endfunction()
pcl_consensus_add_benchmark(bench_extract)
pcl_consensus_add_benchmark(bench_ball_pivoting)
pcl_consensus_add_benchmark(bench_tangent_delaunay)
pcl_consensus_add_benchmark(bench_tiled)
pcl_consensus_add_benchmark(bench_cloud_io)
option(PCL_CONSENSUS_BENCH_PEERS "Benchmarks also time peer libraries (Open3D)" OFF)
if(PCL_CONSENSUS_BENCH_PEERS)
  find_package(Open3D REQUIRED)
  target_link_libraries(bench_ball_pivoting PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_ball_pivoting PRIVATE PCL_CONSENSUS_HAVE_OPEN3D)
endif()

# End-to-end comparison (README "How it compares"; benchmarks/compare.sh runs it). The
# peers are optional and found only here: the library never depends on them.
add_executable(bench_compare bench_compare.cpp bench_compare_open3d.cpp
                             bench_compare_cgal.cpp)
target_link_libraries(bench_compare PRIVATE pcl_consensus_internal)
pcl_consensus_set_warnings(bench_compare)
if(PCL_CONSENSUS_BENCH_PEERS)
  target_link_libraries(bench_compare PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_compare PRIVATE PCL_CONSENSUS_HAVE_OPEN3D)
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    set_source_files_properties(bench_compare_cgal.cpp PROPERTIES
      COMPILE_DEFINITIONS PCL_CONSENSUS_HAVE_CGAL)
    target_link_libraries(bench_compare PRIVATE CGAL::CGAL)
  else()
    message(WARNING "PCL_CONSENSUS_BENCH_PEERS: CGAL not found (apt libcgal-dev); "
                    "bench_compare runs without CGAL's advancing front")
  endif()
endif()

# Organized depth frames: OrganizedGridSampler consensus beside pcl::OrganizedFastMesh.
add_executable(bench_organized bench_organized.cpp)
target_link_libraries(bench_organized PRIVATE pcl_consensus_internal)
pcl_consensus_set_warnings(bench_organized)

# MlsProjection beside pcl::MovingLeastSquares: time (1 and 2 threads) and agreement.
add_executable(bench_mls bench_mls.cpp)
target_link_libraries(bench_mls PRIVATE pcl_consensus_internal)
target_include_directories(bench_mls PRIVATE ${PROJECT_SOURCE_DIR}/test)
pcl_consensus_set_warnings(bench_mls)

# HoleFiller beside CGAL's triangulate_refine_and_fair_hole (docs/hole-filling.md;
# benchmarks/results/hole_filling.md is its output). CGAL is header-only (libcgal-dev).
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_hole_filling bench_hole_filling.cpp)
  target_link_libraries(bench_hole_filling PRIVATE pcl_consensus CGAL::CGAL)
  set(hole_data "${PROJECT_SOURCE_DIR}/../shared/data")
  if(PCL_CONSENSUS_TEST_DATA_DIR)
    set(hole_data "${PCL_CONSENSUS_TEST_DATA_DIR}")
  endif()
  target_compile_definitions(bench_hole_filling PRIVATE CGAL_EIGEN3_ENABLED
    PCL_CONSENSUS_TEST_DATA_DIR="${hole_data}")
  target_include_directories(bench_hole_filling PRIVATE ${PROJECT_SOURCE_DIR}/test)
else()
  message(STATUS "CGAL not found (apt libcgal-dev): bench_hole_filling is not built")
endif()

# Google Benchmark programs (never tests: timings live here, not in ctest).
find_package(benchmark REQUIRED)

function(pcl_consensus_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    PCL_CONSENSUS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  pcl_consensus_set_warnings(${name})
endfunction()
pcl_consensus_add_benchmark(bench_extract)
pcl_consensus_add_benchmark(bench_ball_pivoting)
option(PCL_CONSENSUS_BENCH_PEERS "Benchmarks also time peer libraries (Open3D)" OFF)
if(PCL_CONSENSUS_BENCH_PEERS)
  find_package(Open3D REQUIRED)
  target_link_libraries(bench_ball_pivoting PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_ball_pivoting PRIVATE PCL_CONSENSUS_HAVE_OPEN3D)
endif()

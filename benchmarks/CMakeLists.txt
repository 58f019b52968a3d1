# Google Benchmark programs (never tests: timings live here, not in ctest).
find_package(benchmark REQUIRED)

function(pcl_consensus_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    PCL_CONSENSUS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  pcl_consensus_set_warnings(${name})
endfunction()

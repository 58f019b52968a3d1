# libFuzzer targets (issue 8): clang only. Each target compiles the few library sources
# it exercises with the fuzzer's instrumentation (plus ASan and UBSan), so building them
# needs neither the whole library nor the tests.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PCL_CONSENSUS_BUILD_FUZZERS needs clang: configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (and -DCMAKE_C_COMPILER=clang)")
endif()

set(PCL_CONSENSUS_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                             -fno-omit-frame-pointer -g)

function(pcl_consensus_add_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include
                                             ${PROJECT_BINARY_DIR}/include
                                             ${PROJECT_SOURCE_DIR}/src
                                             ${PROJECT_SOURCE_DIR}/test)
  target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE ${PCL_DEFINITIONS})
  target_compile_options(${name} PRIVATE ${PCL_CONSENSUS_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${PCL_CONSENSUS_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  pcl_consensus_set_warnings(${name})
endfunction()

pcl_consensus_add_fuzzer(fuzz_extractor ${PROJECT_SOURCE_DIR}/src/core/consensus_extractor.cpp
                         ${PROJECT_SOURCE_DIR}/src/core/manifold_builder.cpp
                         ${PROJECT_SOURCE_DIR}/src/core/triangle_votes.cpp)
# The extractor and the vote table size their OpenMP teams (parallel.h) and split a few
# read-only loops over them: the runtime must be linked (the fuzzer runs one thread).
target_link_libraries(fuzz_extractor PRIVATE pcl_common OpenMP::OpenMP_CXX)

# The loader and all its readers (src/io/), instrumented: no PCL or VTK reader is involved.
pcl_consensus_add_fuzzer(fuzz_cloud_io ${PROJECT_SOURCE_DIR}/src/io/cloud_io.cpp
                         ${PROJECT_SOURCE_DIR}/src/io/atomic_file.cpp
                         ${PROJECT_SOURCE_DIR}/src/io/read_pcd.cpp
                         ${PROJECT_SOURCE_DIR}/src/io/read_ply.cpp
                         ${PROJECT_SOURCE_DIR}/src/io/read_text_formats.cpp
                         ${PROJECT_SOURCE_DIR}/src/io/read_vtk.cpp)
target_link_libraries(fuzz_cloud_io PRIVATE pcl_common)

# One GoogleTest executable per public header (test_<header>.cpp), each registered with ctest.
find_package(GTest 1.12 REQUIRED)

# Shared data lives beside the project checkout; a test that needs it skips itself with a
# message when the folder is absent (a user's checkout), CI always has it.
set(PCL_CONSENSUS_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

function(pcl_consensus_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LABELS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PCL_CONSENSUS_TEST_DATA_DIR="${PCL_CONSENSUS_TEST_DATA_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  pcl_consensus_set_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  # "unit": the GoogleTest suites (what the sanitizer stage runs), plus any label given.
  set(labels unit ${ARG_LABELS})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
endfunction()

pcl_consensus_add_test(test_triangle)
pcl_consensus_add_test(test_triangle_votes)
pcl_consensus_add_test(test_geometry)
pcl_consensus_add_test(test_triangle_clash_filter)
pcl_consensus_add_test(test_ball_pivoting)
pcl_consensus_add_test(test_ball_pivoting_sampler)
pcl_consensus_add_test(test_rank_bitmap) # internal header src/core/rank_bitmap.h
target_include_directories(test_rank_bitmap PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_manifold_builder)
pcl_consensus_add_test(test_consensus_extractor)
pcl_consensus_add_test(test_tiling)
pcl_consensus_add_test(test_seam_zipper)
pcl_consensus_add_test(test_consensus_reconstruction)
pcl_consensus_add_test(test_mesh_report)
pcl_consensus_add_test(test_tiled_consensus_reconstruction)
pcl_consensus_add_test(test_organized_grid_sampler)
pcl_consensus_add_test(test_cloud_io)
# The internal readers behind cloud_io.h (src/io/readers.h), against PCL's and VTK's.
pcl_consensus_add_test(test_io_readers)
target_include_directories(test_io_readers PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_normal_orientation)
pcl_consensus_add_test(test_exponential_map)
pcl_consensus_add_test(test_delaunay_2d)
pcl_consensus_add_test(test_tangent_delaunay_sampler)
pcl_consensus_add_test(test_reconstruction_sampler)
# Bad-input battery (issue 8): a hang fails through the timeout, not by waiting forever.
# The tiled cases are their own ctest entry, so their outcome is seen apart.
pcl_consensus_add_test(test_robustness TIMEOUT 300 LABELS robustness)
set_tests_properties(test_robustness PROPERTIES
  ENVIRONMENT "GTEST_FILTER=-RobustnessTiled.*")
add_test(NAME test_robustness_tiled COMMAND test_robustness
         --gtest_filter=RobustnessTiled.*)
set_tests_properties(test_robustness_tiled PROPERTIES TIMEOUT 300 LABELS "unit;robustness")

# The installed package works from an outside project (find_package + imported target).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 LABELS install)

# The thin apps, end to end.
if(TARGET pcl_consensus_report)
  add_test(NAME app_report_bunny
    COMMAND pcl_consensus_report ${PCL_CONSENSUS_TEST_DATA_DIR}/bun_zipper.ply --summary)
  set_tests_properties(app_report_bunny PROPERTIES
    PASS_REGULAR_EXPRESSION "points 35947, faces 69451, coverage 96.90%, non-manifold 0")
  # Usage and unreadable meshes: exact exit codes and one stderr line (a crash fails).
  add_test(NAME app_report_errors
    COMMAND ${CMAKE_COMMAND} -DREPORT_APP=$<TARGET_FILE:pcl_consensus_report>
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/app_report_errors
            -P ${CMAKE_CURRENT_SOURCE_DIR}/app/report_app_errors.cmake)
endif()

# pcl_consensus_mesh end to end: exit codes, messages, topology of the written meshes
# (its --report and pcl_consensus_report reading the file back), every format.
if(TARGET pcl_consensus_mesh AND TARGET pcl_consensus_report)
  foreach(case example formats bpa_and_mls samplers bunny_from_meshes kinect_nan estimated_normals
          usage_errors input_errors no_mesh)
    add_test(NAME app_mesh_${case}
      COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:pcl_consensus_mesh>
              -DREPORT_APP=$<TARGET_FILE:pcl_consensus_report>
              -DDATA=${PCL_CONSENSUS_TEST_DATA_DIR}
              -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/data/bunny_8709_normals.ply
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/app_mesh_work -DCASE=${case}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/app/mesh_app_case.cmake)
    set_tests_properties(app_mesh_${case} PROPERTIES TIMEOUT 600
      SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endforeach()
endif()

# pcl_consensus_render: usage errors need no display; the picture itself is rendered only
# under xvfb-run (Debian's xvfb), else the test says SKIPPED.
if(TARGET pcl_consensus_render AND TARGET pcl_consensus_mesh)
  find_program(PCL_CONSENSUS_XVFB_RUN xvfb-run)
  add_test(NAME app_render
    COMMAND ${CMAKE_COMMAND} -DRENDER=$<TARGET_FILE:pcl_consensus_render>
            -DAPP=$<TARGET_FILE:pcl_consensus_mesh> -DXVFB_RUN=${PCL_CONSENSUS_XVFB_RUN}
            -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/data/bunny_8709_normals.ply
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/app_render_work
            -P ${CMAKE_CURRENT_SOURCE_DIR}/app/render_case.cmake)
  set_tests_properties(app_render PROPERTIES TIMEOUT 120
    SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

# pcl_consensus_mesh on bad inputs and parameters (exit codes, one-line messages, every
# written mesh checked by the independent meshcheck.py), and byte-identical output over
# runs and thread counts for every method.
set(PCL_CONSENSUS_MESHCHECK "${PROJECT_SOURCE_DIR}/../shared/tools/meshcheck.py"
    CACHE FILEPATH "Independent mesh checker (shared/tools/meshcheck.py)")
# The system python3: its numpy/scipy are the apt packages of the Quick start (a python3
# earlier on PATH, e.g. pyenv's, may have none).
find_program(PCL_CONSENSUS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PCL_CONSENSUS_PYTHON3)
  find_program(PCL_CONSENSUS_PYTHON3 NAMES python3)
endif()
if(TARGET pcl_consensus_mesh AND PCL_CONSENSUS_PYTHON3)
  set(sanitized_flag "")
  if(PCL_CONSENSUS_SANITIZE)
    set(sanitized_flag --sanitized)
  endif()
  foreach(mode battery determinism)
    add_test(NAME app_${mode}
      COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/app/app_battery.py ${mode}
              --app $<TARGET_FILE:pcl_consensus_mesh> --data ${PCL_CONSENSUS_TEST_DATA_DIR}
              --checker ${PCL_CONSENSUS_MESHCHECK} --work ${CMAKE_CURRENT_BINARY_DIR}
              ${sanitized_flag})
    set_tests_properties(app_${mode} PROPERTIES TIMEOUT 900 LABELS robustness
      SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endforeach()
endif()

# Sanitized builds stop at the first report, with a stack trace for UBSan too.
if(PCL_CONSENSUS_SANITIZE)
  get_property(pcl_consensus_tests DIRECTORY PROPERTY TESTS)
  set_property(TEST ${pcl_consensus_tests} APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endif()

# One GoogleTest executable per public header (test_<header>.cpp), each registered with ctest.
find_package(GTest 1.12 REQUIRED)

# Shared data lives beside the project checkout; a test that needs it skips itself with a
# message when the folder is absent (a user's checkout), CI always has it.
set(PCL_CONSENSUS_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

# Skipped must read Skipped (issue 12): every entry runs through run_reporting_skips.sh,
# which prints "SKIPPED:" (the skip regex of every entry here) when GoogleTest skipped a
# case of a run that otherwise passed, or when a --needs file is absent; a failure stays a
# failure. A skip marks the whole entry, so the cases that can skip (shared data, a
# sanitizer) are their own entries: SPLIT <suffix> <gtest filter> registers
# <name>_<suffix> running only those cases, and the entry <name> runs the rest. That is six
# more process starts than one entry per executable, where per-case registration
# (gtest_discover_tests) would make 229 entries and ~25 s of process starts, rename every
# entry the sanitizer stage selects, and give no protection from the skip regex's
# precedence over the exit code (hence the wrapper). Entries with suffix "data" get the
# label "data": test/check_no_skips.sh fails CI when one of those skipped although the
# data folder exists.
set(PCL_CONSENSUS_RUN_TEST "${CMAKE_CURRENT_SOURCE_DIR}/run_reporting_skips.sh")
set(PCL_CONSENSUS_SKIP_REGEX "SKIPPED:")

function(pcl_consensus_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LABELS;SPLIT" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pcl_consensus_internal GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PCL_CONSENSUS_TEST_DATA_DIR="${PCL_CONSENSUS_TEST_DATA_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  pcl_consensus_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  # "unit": the GoogleTest suites (what the sanitizer stage runs), plus any label given.
  set(labels unit ${ARG_LABELS})
  set(split ${ARG_SPLIT})
  set(excluded "")
  while(split)
    list(POP_FRONT split suffix filter)
    list(APPEND excluded ${filter})
  endwhile()
  set(rest "")
  if(excluded)
    list(JOIN excluded ":" rest)
    set(rest --gtest_filter=-${rest})
  endif()
  add_test(NAME ${name} COMMAND ${PCL_CONSENSUS_RUN_TEST} $<TARGET_FILE:${name}> ${rest})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${labels}"
    SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  set(split ${ARG_SPLIT})
  while(split)
    list(POP_FRONT split suffix filter)
    add_test(NAME ${name}_${suffix}
             COMMAND ${PCL_CONSENSUS_RUN_TEST} $<TARGET_FILE:${name}> --gtest_filter=${filter})
    set(split_labels ${labels})
    if(suffix STREQUAL "data")
      list(APPEND split_labels data)
    endif()
    set_tests_properties(${name}_${suffix} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
      LABELS "${split_labels}" SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  endwhile()
endfunction()

pcl_consensus_add_test(test_triangle)
pcl_consensus_add_test(test_disjoint_sets)
pcl_consensus_add_test(test_triangle_votes)
pcl_consensus_add_test(test_geometry)
pcl_consensus_add_test(test_triangle_clash_filter)
pcl_consensus_add_test(test_ball_pivoting SPLIT data BallPivoting.Bunny)
pcl_consensus_add_test(test_ball_pivoting_sampler)
pcl_consensus_add_test(test_ball_pivoting_kernels) # internal header src/samplers/ball_pivoting_kernels.h
target_include_directories(test_ball_pivoting_kernels PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_ball_pivoting_seed_kernels) # internal header src/samplers/ball_pivoting_seed_kernels.h
target_include_directories(test_ball_pivoting_seed_kernels PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_ball_pivoting_index_kernels) # internal header src/samplers/ball_pivoting_index_kernels.h
target_include_directories(test_ball_pivoting_index_kernels PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_rank_bitmap) # internal header src/core/rank_bitmap.h
target_include_directories(test_rank_bitmap PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_manifold_builder)
pcl_consensus_add_test(test_consensus_extractor)
pcl_consensus_add_test(test_hole_filler)
target_include_directories(test_hole_filler PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_tiling)
pcl_consensus_add_test(test_seam_zipper)
pcl_consensus_add_test(test_consensus_reconstruction)
# MeshReportVsMeshcheck: shared/tools/meshcheck.py (beside the data) and numpy.
pcl_consensus_add_test(test_mesh_report SPLIT data MeshReportVsMeshcheck.*)
pcl_consensus_add_test(test_tiled_consensus_reconstruction)
pcl_consensus_add_test(test_tile_executor) # the executor contract, threads as processes
pcl_consensus_add_test(test_organized_grid_sampler SPLIT data OrganizedGridSampler.Kinect*)
pcl_consensus_add_test(test_cloud_io)
# The internal readers behind cloud_io.h (src/io/readers.h), against PCL's and VTK's.
# VTK's reader cannot run under ASan (see the test): its own entry, so the sanitizer
# stage's test_io_readers is the rest, all of which runs there.
pcl_consensus_add_test(test_io_readers SPLIT data IoReaders.*OnSharedData
                       vtk IoReaders.VtkMatchesVtkOnWhatPclWrites)
target_include_directories(test_io_readers PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_normal_orientation)
pcl_consensus_add_test(test_orientation_scenes SPLIT data OrientationScenesData.*)
pcl_consensus_add_test(test_duplicate_points)
target_include_directories(test_duplicate_points PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_outlier_points)
target_include_directories(test_outlier_points PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_layer_detection)
pcl_consensus_add_test(test_denoise)
pcl_consensus_add_test(test_depth_denoise)
target_include_directories(test_depth_denoise PRIVATE ${PROJECT_SOURCE_DIR}/src)
pcl_consensus_add_test(test_mls_projection)
pcl_consensus_add_test(test_point_grid) # internal header src/pipeline/point_grid.h
target_include_directories(test_point_grid PRIVATE ${PROJECT_SOURCE_DIR}/src/pipeline)
pcl_consensus_add_test(test_exponential_map)
pcl_consensus_add_test(test_neighbour_graph)
pcl_consensus_add_test(test_delaunay_2d)
pcl_consensus_add_test(test_tangent_delaunay_sampler SPLIT data TangentDelaunaySamplerData.*)
pcl_consensus_add_test(test_reconstruction_sampler)
pcl_consensus_add_test(test_mesh_list_sampler)
pcl_consensus_add_test(test_pipeline SPLIT data MeshingPipelineData.*)
pcl_consensus_add_test(test_pipeline_options)
pcl_consensus_add_test(test_progress) # RunControl: progress, cancellation, concurrent use
pcl_consensus_add_test(test_atomic_file)
pcl_consensus_add_test(test_concurrent_use) # two threads, shared samplers: sequential results
# Bad-input battery (issue 8): a hang fails through the timeout, not by waiting forever.
# The tiled cases are their own ctest entry, so their outcome is seen apart.
pcl_consensus_add_test(test_robustness TIMEOUT 300 LABELS robustness
                       SPLIT tiled RobustnessTiled.* data RobustnessClouds.OrganizedKinectFrame)

# The installed package works from an outside project (find_package + imported target),
# installs exactly the public headers, and each of them compiles alone with -Werror.
set(expected_headers)
foreach(h ${PCL_CONSENSUS_PUBLIC_HEADERS} ${PCL_CONSENSUS_GENERATED_HEADERS})
  get_filename_component(name ${h} NAME)
  list(APPEND expected_headers ${name})
endforeach()
if(TARGET pcl_consensus_mpi)
  foreach(h ${PCL_CONSENSUS_MPI_PUBLIC_HEADERS})
    get_filename_component(name ${h} NAME)
    list(APPEND expected_headers ${name})
  endforeach()
endif()
string(REPLACE ";" "," expected_headers "${expected_headers}") # ctest splits on ";"
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          "-DEXPECTED_HEADERS=${expected_headers}"
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 LABELS install)

# The user documentation: README length and no history, links, the quick-start line as
# printed, every app option documented (test/check_docs.py).
if(TARGET pcl_consensus_mesh)
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_Interpreter_FOUND)
    add_test(NAME docs_check
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py
              ${PROJECT_SOURCE_DIR} $<TARGET_FILE:pcl_consensus_mesh>)
    set_tests_properties(docs_check PROPERTIES TIMEOUT 120 LABELS docs)
  endif()
endif()

# The thin apps, end to end.
if(TARGET pcl_consensus_report)
  add_test(NAME app_report_bunny
    COMMAND ${PCL_CONSENSUS_RUN_TEST} --needs ${PCL_CONSENSUS_TEST_DATA_DIR}/bun_zipper.ply
            $<TARGET_FILE:pcl_consensus_report> ${PCL_CONSENSUS_TEST_DATA_DIR}/bun_zipper.ply
            --summary)
  set_tests_properties(app_report_bunny PROPERTIES LABELS data
    SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}"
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
          usage_errors input_errors no_mesh watertight)
    add_test(NAME app_mesh_${case}
      COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:pcl_consensus_mesh>
              -DREPORT_APP=$<TARGET_FILE:pcl_consensus_report>
              -DDATA=${PCL_CONSENSUS_TEST_DATA_DIR}
              -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/data/bunny_8709_normals.ply
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/app_mesh_work -DCASE=${case}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/app/mesh_app_case.cmake)
    set_tests_properties(app_mesh_${case} PROPERTIES TIMEOUT 600
      SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  endforeach()
  # The cases on the shared data (need_data() in mesh_app_case.cmake).
  set_tests_properties(app_mesh_bunny_from_meshes app_mesh_kinect_nan
                       app_mesh_estimated_normals app_mesh_watertight PROPERTIES LABELS data)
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
    SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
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
  # battery: bad inputs and parameters; data: the battery's case on the shared data (its
  # own entry, so a missing folder reads Skipped); determinism: byte-identical outputs.
  foreach(mode battery data determinism)
    add_test(NAME app_${mode}
      COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/app/app_battery.py ${mode}
              --app $<TARGET_FILE:pcl_consensus_mesh> --data ${PCL_CONSENSUS_TEST_DATA_DIR}
              --checker ${PCL_CONSENSUS_MESHCHECK} --work ${CMAKE_CURRENT_BINARY_DIR}
              ${sanitized_flag})
    set_tests_properties(app_${mode} PROPERTIES TIMEOUT 900 LABELS robustness
      SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  endforeach()
  set_tests_properties(app_data PROPERTIES LABELS "robustness;data")
  # Faults of the run (issue 17) and the progress display (issue 18): a pseudo-terminal,
  # RLIMIT_FSIZE, SIGKILL mid-write, SIGINT/SIGTERM, --max-memory, RLIMIT_AS (ulimit -v).
  add_test(NAME app_faults
    COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/app/faults_app.py
            --app $<TARGET_FILE:pcl_consensus_mesh>
            --cloud ${PROJECT_SOURCE_DIR}/examples/data/bunny_8709_normals.ply
            --work ${CMAKE_CURRENT_BINARY_DIR} ${sanitized_flag})
  set_tests_properties(app_faults PROPERTIES TIMEOUT 600 LABELS robustness)
endif()

# pcl_consensus_mesh_mpi (issue 16), when MPI is found: byte-identical to
# pcl_consensus_mesh --method tiled for mpirun -np 1..4 (a generated cloud; a crop of the
# shared scans), -np 4 on the whole shared scans, a killed rank, usage and input errors.
# Label "mpi".
find_program(PCL_CONSENSUS_MPIRUN NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
if(TARGET pcl_consensus_mesh_mpi AND TARGET pcl_consensus_mesh
   AND TARGET example_generate_big_cloud AND PCL_CONSENSUS_MPIRUN AND PCL_CONSENSUS_PYTHON3)
  foreach(case generated data scans fault errors)
    add_test(NAME mpi_${case}
      COMMAND ${PCL_CONSENSUS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_cases.py ${case}
              --app $<TARGET_FILE:pcl_consensus_mesh_mpi>
              --mesh $<TARGET_FILE:pcl_consensus_mesh>
              --generator $<TARGET_FILE:example_generate_big_cloud>
              --mpirun ${PCL_CONSENSUS_MPIRUN} --data ${PCL_CONSENSUS_TEST_DATA_DIR}
              --work ${CMAKE_CURRENT_BINARY_DIR}/mpi_work)
    set_tests_properties(mpi_${case} PROPERTIES TIMEOUT 900 LABELS mpi
      SKIP_REGULAR_EXPRESSION "${PCL_CONSENSUS_SKIP_REGEX}")
  endforeach()
  set_tests_properties(mpi_data mpi_scans PROPERTIES LABELS "mpi;data")
endif()

# Sanitized builds stop at the first report, with a stack trace for UBSan too.
if(PCL_CONSENSUS_SANITIZE)
  get_property(pcl_consensus_tests DIRECTORY PROPERTY TESTS)
  set_property(TEST ${pcl_consensus_tests} APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endif()

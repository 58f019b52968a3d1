# The Python module pcl_consensus (docs/python.md): a pybind11 extension
# pcl_consensus._core over the library, and the pure-Python package around it.
#
# Optional like ROS and MPI: without pybind11 or the Python headers a STATUS message says
# so and nothing here is built. The interpreter: Python3_EXECUTABLE when given, else the
# first of `python3` on PATH, /usr/bin/python3 and /usr/local/bin/python3 that can import
# NumPy (a pyenv or venv python without NumPy may come first on PATH; the module must be
# built for the interpreter that runs it, and its ABI is that interpreter's).
#
# Build tree: build/python/pcl_consensus/ is the importable package
# (PYTHONPATH=build/python). Install (component "python": cmake --install build
# --component python installs only it): PCL_CONSENSUS_PYTHON_INSTALL_DIR, relative to the
# install prefix unless absolute; default the interpreter's own platlib relative to the
# prefix it lives under (Debian: lib/python3.11/dist-packages under /usr/local, where
# /usr/bin/python3 looks), else lib/python3.X/site-packages.

if(NOT Python3_EXECUTABLE)
  find_program(PCL_CONSENSUS_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate ${PCL_CONSENSUS_PATH_PYTHON3} /usr/bin/python3 /usr/local/bin/python3)
    if(EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH
            "The Python interpreter the module is built for (one with NumPy)")
        break()
      endif()
    endif()
  endforeach()
endif()

include(GNUInstallDirs)
find_package(Python3 3.7 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pybind11 or the Python 3 headers not found: the Python module "
                 "pcl_consensus is not built (apt-get install pybind11-dev python3-dev)")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_rc
                OUTPUT_QUIET ERROR_QUIET)
if(NOT numpy_rc EQUAL 0)
  message(STATUS "${Python3_EXECUTABLE} has no NumPy: the module builds but cannot be "
                 "imported or tested (apt-get install python3-numpy)")
endif()
message(STATUS "Python module pcl_consensus for ${Python3_EXECUTABLE} "
               "(${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no LTO (the module is glue over the static library; LTO only slows its
# link), symbols still hidden.
pybind11_add_module(pcl_consensus_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/run_watcher.cpp
  src/options_binding.cpp
  src/pipeline_binding.cpp
  src/samplers_binding.cpp
  src/classes_binding.cpp
  src/io_binding.cpp)
target_link_libraries(pcl_consensus_python PRIVATE pcl_consensus)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # The static library's symbols stay inside the module (only PyInit__core is exported).
  target_link_options(pcl_consensus_python PRIVATE "LINKER:--exclude-libs,ALL")
endif()
target_include_directories(pcl_consensus_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/pcl_consensus)
set_target_properties(pcl_consensus_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
if(BUILD_SHARED_LIBS) # the module then loads libpcl_consensus.so from the prefix
  set_target_properties(pcl_consensus_python PROPERTIES
    INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
endif()
pcl_consensus_set_warnings(pcl_consensus_python)

# The pure-Python part, copied beside _core so that build/python is importable.
set(PCL_CONSENSUS_PYTHON_FILES __init__.py _open3d.py _progress.py _core.pyi py.typed)
foreach(file ${PCL_CONSENSUS_PYTHON_FILES})
  configure_file(pcl_consensus/${file} ${package_dir}/${file} COPYONLY)
endforeach()

if(NOT PCL_CONSENSUS_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  file(RELATIVE_PATH relative ${CMAKE_INSTALL_PREFIX} "${platlib}")
  if(platlib AND NOT relative MATCHES "^\\.\\.")
    set(default_dir ${relative})
  else()
    set(default_dir
        lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(PCL_CONSENSUS_PYTHON_INSTALL_DIR ${default_dir} CACHE STRING
      "Where cmake --install puts the package pcl_consensus (relative: to the prefix)")
endif()
install(TARGETS pcl_consensus_python
        LIBRARY DESTINATION ${PCL_CONSENSUS_PYTHON_INSTALL_DIR}/pcl_consensus COMPONENT python)
foreach(file ${PCL_CONSENSUS_PYTHON_FILES})
  install(FILES pcl_consensus/${file}
          DESTINATION ${PCL_CONSENSUS_PYTHON_INSTALL_DIR}/pcl_consensus COMPONENT python)
endforeach()

# Tests: pytest under the interpreter the module is for, from the build tree.
if(PCL_CONSENSUS_BUILD_TESTS)
  set(mesh_app "")
  if(TARGET pcl_consensus_mesh) # tests comparing with the app skip without it
    set(mesh_app $<TARGET_FILE:pcl_consensus_mesh>)
  endif()
  set(pytest_env
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
      "PCL_CONSENSUS_TEST_DATA_DIR=${PCL_CONSENSUS_TEST_DATA_DIR}"
      "PCL_CONSENSUS_MESH_APP=${mesh_app}"
      "PYTHONDONTWRITEBYTECODE=1")
  set(run_test ${PROJECT_SOURCE_DIR}/test/run_reporting_skips.sh)
  set(pytest ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
             ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # Entries run through run_reporting_skips.sh: a pytest skip reads Skipped in ctest.
  add_test(NAME python_tests
           COMMAND ${run_test} ${pytest} -m "not data")
  add_test(NAME python_tests_data
           COMMAND ${run_test}
                   --needs ${PCL_CONSENSUS_TEST_DATA_DIR}/bunny_34834_normals.ply
                   ${pytest} -m data)
  set_tests_properties(python_tests PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "${pytest_env}" SKIP_REGULAR_EXPRESSION "SKIPPED:")
  set_tests_properties(python_tests_data PROPERTIES LABELS "python;data" TIMEOUT 900
    ENVIRONMENT "${pytest_env}" SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

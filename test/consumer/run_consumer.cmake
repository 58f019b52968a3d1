# ctest driver: install the build tree into a scratch prefix, check that it holds exactly
# the public headers, then configure, build and run test/consumer against it (which also
# compiles every installed header on its own with -Werror).
# Arguments: -DBUILD_DIR= -DSOURCE_DIR= -DWORK_DIR= -DEXPECTED_HEADERS=a.h,b.h,...
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()

file(GLOB_RECURSE installed RELATIVE ${WORK_DIR}/prefix/include/pcl_consensus
     ${WORK_DIR}/prefix/include/pcl_consensus/*)
list(SORT installed)
string(REPLACE "," ";" expected "${EXPECTED_HEADERS}")
list(SORT expected)
if(NOT installed STREQUAL expected)
  set(extra ${installed})
  list(REMOVE_ITEM extra ${expected})
  set(missing ${expected})
  list(REMOVE_ITEM missing ${installed})
  message(FATAL_ERROR "installed headers differ from the public list "
                      "(cmake/PclConsensusPublicHeaders.cmake): not public but installed: "
                      "[${extra}]; public but not installed: [${missing}]")
endif()
list(LENGTH installed count)
message(STATUS "installed headers: ${count}, exactly the public list")

string(REPLACE ";" "," headers_arg "${installed}")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build
                -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                "-DPUBLIC_HEADERS=${headers_arg}"
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer configure failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2 RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer build failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "consumer run failed: ${rc}")
endif()

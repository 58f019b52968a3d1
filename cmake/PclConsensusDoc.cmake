# The API reference: `cmake --build build --target doc` runs Doxygen over the public
# headers only (cmake/PclConsensusPublicHeaders.cmake, plus the generated headers in
# PCL_CONSENSUS_GENERATED_HEADERS, absolute paths, may be empty) into build/doc/html.
# Any Doxygen warning (an undocumented public class, member, parameter or return value,
# a malformed command) fails the target. Doxygen is optional: without it there is no
# `doc` target and a STATUS line says so.
find_package(Doxygen QUIET)
if(NOT DOXYGEN_FOUND)
  message(STATUS "Doxygen not found: no 'doc' target (the API reference); apt install doxygen")
  return()
endif()

include(PclConsensusPublicHeaders)
if(NOT DEFINED PCL_CONSENSUS_GENERATED_HEADERS)
  set(PCL_CONSENSUS_GENERATED_HEADERS "")
endif()

# Doxygen's INPUT: space-separated, each path quoted.
set(PCL_CONSENSUS_DOC_INPUT "\"${PROJECT_SOURCE_DIR}/docs/api-mainpage.md\" \\
                         \"${PROJECT_SOURCE_DIR}/docs/api-namespace.dox\"")
foreach(header IN LISTS PCL_CONSENSUS_PUBLIC_HEADERS PCL_CONSENSUS_MPI_PUBLIC_HEADERS)
  string(APPEND PCL_CONSENSUS_DOC_INPUT " \\\n                         \"${PROJECT_SOURCE_DIR}/${header}\"")
endforeach()
foreach(header IN LISTS PCL_CONSENSUS_GENERATED_HEADERS)
  string(APPEND PCL_CONSENSUS_DOC_INPUT " \\\n                         \"${header}\"")
endforeach()

set(PCL_CONSENSUS_DOC_OUTPUT_DIR ${PROJECT_BINARY_DIR}/doc)
configure_file(${PROJECT_SOURCE_DIR}/docs/Doxyfile.in ${PCL_CONSENSUS_DOC_OUTPUT_DIR}/Doxyfile @ONLY)

set(PCL_CONSENSUS_DOC_DEPENDS ${PROJECT_SOURCE_DIR}/docs/api-mainpage.md
    ${PROJECT_SOURCE_DIR}/docs/api-namespace.dox ${PCL_CONSENSUS_GENERATED_HEADERS})
foreach(header IN LISTS PCL_CONSENSUS_PUBLIC_HEADERS PCL_CONSENSUS_MPI_PUBLIC_HEADERS)
  list(APPEND PCL_CONSENSUS_DOC_DEPENDS ${PROJECT_SOURCE_DIR}/${header})
endforeach()

add_custom_target(doc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PCL_CONSENSUS_DOC_OUTPUT_DIR}
  COMMAND Doxygen::doxygen ${PCL_CONSENSUS_DOC_OUTPUT_DIR}/Doxyfile
  WORKING_DIRECTORY ${PCL_CONSENSUS_DOC_OUTPUT_DIR}
  DEPENDS ${PCL_CONSENSUS_DOC_DEPENDS}
  COMMENT "API reference (Doxygen, warnings are errors) -> ${PCL_CONSENSUS_DOC_OUTPUT_DIR}/html"
  VERBATIM)

# A tiny outside project: proves `find_package(pcl_consensus)` on an installed tree works,
# and that every installed header compiles on its own with -Wall -Wextra -Werror.
cmake_minimum_required(VERSION 3.16)
project(pcl_consensus_consumer LANGUAGES C CXX)
find_package(pcl_consensus REQUIRED)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pcl_consensus::pcl_consensus)

# One translation unit per public header (PUBLIC_HEADERS: the installed names, comma
# separated). Our own
# headers must not hide behind -isystem, so the imported target's include directories are
# not system ones here; its dependencies (PCL, Eigen) stay system (INTERFACE_SYSTEM_...).
set(units)
string(REPLACE "," ";" public_headers "${PUBLIC_HEADERS}")
foreach(header ${public_headers})
  string(MAKE_C_IDENTIFIER ${header} id)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/include_${id}.cpp)
  file(WRITE ${unit} "#include <pcl_consensus/${header}>\n#include <pcl_consensus/${header}> // guarded\n")
  list(APPEND units ${unit})
endforeach()
if(units)
  add_library(each_header OBJECT ${units})
  target_link_libraries(each_header PRIVATE pcl_consensus::pcl_consensus)
  target_compile_options(each_header PRIVATE -Wall -Wextra -Werror)
  set_target_properties(each_header PROPERTIES NO_SYSTEM_FROM_IMPORTED ON)
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND) # for mpi_tile_executor.h; MPI's own headers stay system ones
    target_include_directories(each_header SYSTEM PRIVATE ${MPI_CXX_INCLUDE_DIRS})
  endif()
  add_dependencies(consumer each_header)
endif()

# A tiny outside project: proves `find_package(pcl_consensus)` on an installed tree works.
cmake_minimum_required(VERSION 3.16)
project(pcl_consensus_consumer LANGUAGES C CXX)
find_package(pcl_consensus REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pcl_consensus::pcl_consensus)

# Build helpers shared by every target: warnings, sanitizers, ccache.

function(pcl_consensus_enable_ccache)
  find_program(PCL_CONSENSUS_CCACHE ccache)
  if(PCL_CONSENSUS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${PCL_CONSENSUS_CCACHE} PARENT_SCOPE)
  endif()
endfunction()

function(pcl_consensus_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
endfunction()

# PCL_CONSENSUS_SANITIZE="address,undefined" instruments the target and whatever links it.
function(pcl_consensus_apply_sanitizers target)
  if(PCL_CONSENSUS_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=${PCL_CONSENSUS_SANITIZE} -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=${PCL_CONSENSUS_SANITIZE})
  endif()
endfunction()

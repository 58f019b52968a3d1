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
# At -O1, as the sanitizers' authors advise: GCC compiles the instrumented library ~2.3x
# faster than at -O3 (tiled_consensus_reconstruction.cpp: 67 s against 156 s of CPU, where
# uninstrumented -O3 takes 24 s) and the stacks stay readable. -UNDEBUG keeps the asserts
# of the internal invariants (manifold builder, clash filter) on in the sanitized runs.
function(pcl_consensus_apply_sanitizers target)
  if(PCL_CONSENSUS_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=${PCL_CONSENSUS_SANITIZE} -fno-omit-frame-pointer
                                            -O1 -UNDEBUG)
    target_link_options(${target} PUBLIC -fsanitize=${PCL_CONSENSUS_SANITIZE})
  endif()
endfunction()

# pcl_consensus_render end to end (cmake -P): bad usage exits 2 before any window is made;
# a coloured consensus mesh renders to a real PNG of the requested size (under xvfb-run).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(expect code pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL code)
    message(FATAL_ERROR "expected exit ${code}, got ${rc}: ${ARGN}\n${out}${err}")
  endif()
  if(pattern AND NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "output of ${ARGN} lacks '${pattern}':\n${out}${err}")
  endif()
endfunction()

expect(2 "need at least one MESH.ply" "${RENDER}")
expect(2 "'3' for --size" "${RENDER}" a.ply b.png --size 3)
expect(2 "--labels needs one label per mesh" "${RENDER}" a.ply c.ply b.png --labels x)
expect(2 "unknown option --bogus" "${RENDER}" a.ply b.png --bogus)

if(NOT XVFB_RUN)
  message(STATUS "SKIPPED: xvfb-run not installed (apt-get install xvfb); usage checked only")
  return()
endif()
expect(0 "" "${APP}" "${EXAMPLE}" "${WORK}/m.ply" --sampler bpa --samples 3 --color-by score --quiet)
expect(3 "does not exist" "${XVFB_RUN}" -a "${RENDER}" "${WORK}/none.ply" "${WORK}/x.png")
expect(0 "" "${XVFB_RUN}" -a "${RENDER}" "${WORK}/m.ply" "${WORK}/m.ply" "${WORK}/m.png"
       --size 64x48 --view 30,10 --zoom 1.2)
expect(0 "" "${XVFB_RUN}" -a "${RENDER}" "${WORK}/m.ply" "${WORK}/one.png" --size 32x32
       --labels caption --plain --edges)
file(READ "${WORK}/m.png" head LIMIT 24 HEX)
# PNG signature, then the IHDR chunk: width 128 (two 64-pixel viewports), height 48.
if(NOT head MATCHES "^89504e470d0a1a0a0000000d494844520000008000000030$")
  message(FATAL_ERROR "m.png is not a 128x48 PNG: ${head}")
endif()
file(READ "${WORK}/one.png" head LIMIT 24 HEX)
if(NOT head MATCHES "^89504e470d0a1a0a0000000d494844520000002000000020$")
  message(FATAL_ERROR "one.png is not a 32x32 PNG: ${head}")
endif()

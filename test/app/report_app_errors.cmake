# pcl_consensus_report on unreadable input: exit code exactly 3 and one stderr line, or 2
# for bad usage (the problem, then the usage line); never a signal. Run with -DREPORT_APP=... -DWORK_DIR=...
file(MAKE_DIRECTORY "${WORK_DIR}")

function(expect rc pattern)
  execute_process(COMMAND "${REPORT_APP}" ${ARGN} RESULT_VARIABLE got
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(STRIP "${err}" err)
  string(FIND "${err}" "\n" newline)
  if(NOT got STREQUAL "${rc}" OR NOT err MATCHES "${pattern}"
     OR (rc EQUAL 3 AND NOT newline EQUAL -1))
    message(FATAL_ERROR "${ARGN}: exit ${got} (expected ${rc}), stderr '${err}' "
                        "(expected one line matching '${pattern}')")
  endif()
endfunction()

expect(2 "no mesh given")
expect(2 "unsupported mesh format" "${WORK_DIR}/m.pcd")
expect(3 "cannot open .*nonexistent.ply" "${WORK_DIR}/nonexistent.ply")
file(WRITE "${WORK_DIR}/bad.ply" "ply\nformat ascii 1.0\nelement vertex 3\n")
expect(3 "no end_header" "${WORK_DIR}/bad.ply")
file(WRITE "${WORK_DIR}/bad.off" "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")
expect(3 "bad index in face 0" "${WORK_DIR}/bad.off")
file(WRITE "${WORK_DIR}/bad.vtk" "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n"
                               "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 v\n")
expect(3 "bad.vtk:8: VTK: expected an integer" "${WORK_DIR}/bad.vtk")

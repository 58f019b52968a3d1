# End-to-end cases of pcl_consensus_mesh, one per ctest entry:
#   cmake -DAPP=... -DREPORT_APP=... -DDATA=... -DEXAMPLE=... -DWORK=... -DCASE=name -P this
# A case runs the app, checks its exit code and one-line messages, and checks the meshes
# it writes through the app's own --report JSON and through pcl_consensus_report (an
# independent reader of the written file). Cases needing ../shared/data print
# "SKIPPED: ..." (the test's SKIP_REGULAR_EXPRESSION) when it is absent.
cmake_minimum_required(VERSION 3.19) # string(JSON)

file(MAKE_DIRECTORY "${WORK}")
set(W "${WORK}/${CASE}")
file(REMOVE_RECURSE "${W}")
file(MAKE_DIRECTORY "${W}")

# run(<expected exit code> <stderr regex or ""> args...): runs the app; sets OUT and ERR.
function(run expected err_regex)
  execute_process(COMMAND "${APP}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT "${rc}" STREQUAL "${expected}")
    message(FATAL_ERROR "pcl_consensus_mesh ${ARGN}\n  exit ${rc}, expected ${expected}\n"
                        "  stdout: ${out}\n  stderr: ${err}")
  endif()
  if(err_regex AND NOT err MATCHES "${err_regex}")
    message(FATAL_ERROR "pcl_consensus_mesh ${ARGN}\n  stderr does not match "
                        "'${err_regex}':\n${err}")
  endif()
  if(NOT "${expected}" STREQUAL "0")
    # Every error is one line naming the problem.
    string(REGEX MATCHALL "\n" lines "${err}")
    list(LENGTH lines n)
    if(NOT n EQUAL 1)
      message(FATAL_ERROR "pcl_consensus_mesh ${ARGN}: expected one error line, got:\n${err}")
    endif()
  endif()
  set(OUT "${out}" PARENT_SCOPE)
  set(ERR "${err}" PARENT_SCOPE)
endfunction()

function(json_get var file)
  file(READ "${file}" json)
  string(JSON value GET "${json}" ${ARGN})
  set(${var} "${value}" PARENT_SCOPE)
endfunction()

# A written mesh is manifold, consistently oriented, covers at least min_coverage of the
# points and (when given) agrees with the normals on at least min_agree of its faces.
function(check_report file min_coverage min_agree)
  foreach(key nonmanifold_edges nonmanifold_vertices same_direction_halfedge_pairs
          degenerate_faces duplicate_faces)
    json_get(v "${file}" ${key})
    if(NOT v EQUAL 0)
      message(FATAL_ERROR "${file}: ${key} = ${v}, expected 0")
    endif()
  endforeach()
  json_get(faces "${file}" faces)
  json_get(cov "${file}" vertex_coverage)
  if(faces LESS 1 OR cov LESS min_coverage)
    message(FATAL_ERROR "${file}: faces ${faces}, coverage ${cov} < ${min_coverage}")
  endif()
  if(min_agree)
    json_get(agree "${file}" faces_agree_with_normals)
    if(agree LESS min_agree)
      message(FATAL_ERROR "${file}: faces_agree_with_normals ${agree} < ${min_agree}")
    endif()
  endif()
endfunction()

# The file reads back with pcl_consensus_report: \a faces faces, non-manifold 0.
function(check_readback mesh faces)
  execute_process(COMMAND "${REPORT_APP}" "${mesh}" --summary --no-intersections
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "faces ${faces}, .*non-manifold 0 ")
    message(FATAL_ERROR "${mesh} does not read back (${rc}): ${out} ${err}")
  endif()
endfunction()

macro(need_data)
  if(NOT EXISTS "${DATA}/bunny_34834_normals.ply")
    message("SKIPPED: shared data not found at ${DATA}")
    return()
  endif()
endmacro()

set(SUMMARY "^points [0-9]+, faces [0-9]+, coverage [0-9.]+%( \\(raw [0-9.]+%, [0-9]+ duplicate points\\))?, non-manifold 0 \\(0 edges, 0 vertices\\)(, orientation [^,]+)?(, [0-9]+ outliers left out)?, [0-9.]+ s\n$")

# ---------------------------------------------------------------- successful runs
if(CASE STREQUAL "example")
  run(0 "" "${EXAMPLE}" "${W}/bunny.ply" --report "${W}/r.json")
  if(NOT OUT MATCHES "${SUMMARY}" OR NOT OUT MATCHES "^points 8709, ")
    message(FATAL_ERROR "unexpected summary line: ${OUT}")
  endif()
  check_report("${W}/r.json" 0.99 0.99)
  json_get(inter "${W}/r.json" faces_intersecting)
  json_get(samples "${W}/r.json" samples)
  json_get(cand "${W}/r.json" candidates)
  json_get(read_s "${W}/r.json" stage_seconds read)
  json_get(mem "${W}/r.json" peak_memory_bytes)
  json_get(normals "${W}/r.json" run normals)
  if(NOT inter EQUAL 0 OR samples LESS 2 OR cand LESS 1 OR mem LESS 1
     OR NOT normals STREQUAL "kept")
    message(FATAL_ERROR "report: intersecting ${inter}, samples ${samples}, candidates "
                        "${cand}, read ${read_s} s, memory ${mem}, normals ${normals}")
  endif()
  json_get(faces "${W}/r.json" faces)
  check_readback("${W}/bunny.ply" ${faces})
  # Quiet: nothing on stdout or stderr; the same mesh (deterministic, any thread count).
  run(0 "" "${EXAMPLE}" "${W}/quiet.ply" --quiet --threads 1)
  if(NOT OUT STREQUAL "" OR NOT ERR STREQUAL "")
    message(FATAL_ERROR "--quiet printed: ${OUT} ${ERR}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${W}/bunny.ply" "${W}/quiet.ply"
                  RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    message(FATAL_ERROR "--threads 1 gave a different mesh than the default")
  endif()
  # Progress on stderr, stdout only the summary.
  run(0 "\\[ *[0-9]+%\\] read.*elapsed.*\\[100%\\] done" "${EXAMPLE}" "${W}/p.ply" --progress
      --sampler bpa --samples 4)
  if(NOT OUT MATCHES "${SUMMARY}")
    message(FATAL_ERROR "--progress changed stdout: ${OUT}")
  endif()

elseif(CASE STREQUAL "formats")
  # Every output format reads back; colours and face values where the format has them.
  run(0 "" "${EXAMPLE}" "${W}/m.ply" --report "${W}/r.json" --sampler bpa --samples 4)
  json_get(faces "${W}/r.json" faces)
  run(0 "" "${EXAMPLE}" "${W}/a.ply" --ascii --color-by score --sampler bpa --samples 4 --quiet)
  run(0 "" "${EXAMPLE}" "${W}/m.obj" --sampler bpa --samples 4 --quiet)
  run(0 "" "${EXAMPLE}" "${W}/m.vtk" --color-by quality --sampler bpa --samples 4 --quiet)
  run(0 "" "${EXAMPLE}" "${W}/m.off" --color-by score --sampler bpa --samples 4 --quiet)
  foreach(f m.ply a.ply m.obj m.vtk)
    check_readback("${W}/${f}" ${faces})
  endforeach()
  file(READ "${W}/a.ply" head LIMIT 600)
  if(NOT head MATCHES "property float quality\nproperty uchar red\nproperty uchar green")
    message(FATAL_ERROR "a.ply has no face quality/colour properties:\n${head}")
  endif()
  # OFF (and the other formats) read back as --from-meshes input: the same mesh again.
  run(0 "" "${EXAMPLE}" "${W}/again.ply" --from-meshes "${W}/m.off" "${W}/m.obj"
      --report "${W}/again.json")
  json_get(again "${W}/again.json" faces)
  json_get(dropped "${W}/again.json" run dropped_unmatched)
  if(NOT again EQUAL faces OR NOT dropped EQUAL 0)
    message(FATAL_ERROR "OFF/OBJ read back as ${again} faces (${dropped} dropped), "
                        "expected ${faces}")
  endif()
  # Inputs in every format: XYZ with normals, OFF/OBJ meshes (normals from their faces).
  run(0 "" "${W}/m.off" "${W}/from_off.ply" --report "${W}/off.json" --sampler bpa --samples 4 --quiet)
  json_get(normals "${W}/off.json" run normals)
  if(NOT normals MATCHES "from the input mesh's faces")
    message(FATAL_ERROR "OFF input: normals ${normals}")
  endif()
  check_report("${W}/off.json" 0.95 "")

elseif(CASE STREQUAL "bpa_and_mls")
  run(0 "" "${EXAMPLE}" "${W}/bpa.ply" --method bpa --report "${W}/bpa.json")
  check_report("${W}/bpa.json" 0.9 0.99)
  json_get(samples "${W}/bpa.json" samples)
  if(NOT samples EQUAL 1)
    message(FATAL_ERROR "--method bpa: ${samples} samples")
  endif()
  run(0 "" "${EXAMPLE}" "${W}/bpa1.ply" --method bpa --radii 0.004 --quiet)
  run(0 "MLS \\(radius" "${EXAMPLE}" "${W}/mls.ply" --denoise mls --report "${W}/mls.json")
  check_report("${W}/mls.json" 0.98 0.99)
  json_get(moved "${W}/mls.json" points_moved)
  json_get(n "${W}/mls.json" run mls_points_moved)
  if(NOT moved OR n LESS 8000)
    message(FATAL_ERROR "--denoise mls: points_moved ${moved}, ${n} moved")
  endif()
  run(0 "" "${EXAMPLE}" "${W}/mls2.ply" --denoise mls --mls-radius 0.006 --quiet)

elseif(CASE STREQUAL "samplers")
  # Tangent-space Delaunay, both samplers, and the tiled reconstruction.
  run(0 "" "${EXAMPLE}" "${W}/tsd.ply" --sampler tsd --k 50 --report "${W}/tsd.json")
  check_report("${W}/tsd.json" 0.99 0.99)
  run(0 "" "${EXAMPLE}" "${W}/both.ply" --sampler both --samples 4 --k 40 --report
      "${W}/both.json")
  check_report("${W}/both.json" 0.99 0.99)
  run(0 "" "${EXAMPLE}" "${W}/gp3.ply" --sampler gp3 --report "${W}/gp3.json")
  check_report("${W}/gp3.json" 0.99 0.99)
  run(0 "tiled: [0-9]+ cells" "${EXAMPLE}" "${W}/tiled.ply" --method tiled --tile-points 3000
      --sampler bpa --samples 4 --report "${W}/tiled.json" --color-by cell)
  check_report("${W}/tiled.json" 0.99 0.99)
  json_get(cells "${W}/tiled.json" stage_seconds cells)
  json_get(faces "${W}/tiled.json" faces)
  check_readback("${W}/tiled.ply" ${faces})

elseif(CASE STREQUAL "bunny_from_meshes")
  need_data()
  # The original zippered bunny and a consensus mesh of the same points: their consensus.
  run(0 "" "${DATA}/bunny_34834_normals.ply" "${W}/c.ply" --sampler bpa --samples 4 --quiet)
  run(0 "" "${DATA}/bunny_34834_normals.ply" "${W}/fm.ply" --from-meshes
      "${DATA}/bun_zipper.ply" "${W}/c.ply" --report "${W}/fm.json" --color-by score)
  check_report("${W}/fm.json" 0.99 0.99)
  json_get(samples "${W}/fm.json" samples)
  json_get(tri "${W}/fm.json" run mesh_triangles)
  if(NOT samples EQUAL 2 OR tri LESS 69451)
    message(FATAL_ERROR "--from-meshes: ${samples} samples, ${tri} triangles read")
  endif()
  # A mesh with a vertex no input point matches: its triangles are dropped, counted.
  file(WRITE "${W}/stray.off" "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n5 5 5\n3 0 1 2\n3 0 2 3\n")
  run(0 "dropped 2 of [0-9]+ triangles with a vertex matching no INPUT point" "${DATA}/bunny_34834_normals.ply" "${W}/s.ply"
      --from-meshes "${W}/stray.off" "${DATA}/bun_zipper.ply" --report "${W}/s.json")
  json_get(dropped "${W}/s.json" run dropped_unmatched)
  if(NOT dropped EQUAL 2)
    message(FATAL_ERROR "stray.off: ${dropped} dropped, expected 2")
  endif()

elseif(CASE STREQUAL "kinect_nan")
  need_data()
  # Organized Kinect frame, no normals: NaN points dropped (counted), normals estimated and
  # oriented toward the sensor. One fast BPA pass keeps the test short.
  run(0 "dropped 52744 of 307200 points with NaN/Inf" "${DATA}/office1_kinect_organized.pcd"
      "${W}/k.ply" --method bpa --radii 0.01 --report "${W}/k.json")
  check_report("${W}/k.json" 0.5 0.99)
  json_get(points "${W}/k.json" points)
  json_get(dropped "${W}/k.json" run dropped_non_finite)
  json_get(normals "${W}/k.json" run normals)
  if(NOT points EQUAL 254456 OR NOT dropped EQUAL 52744 OR NOT normals MATCHES "sensor")
    message(FATAL_ERROR "kinect: ${points} points, ${dropped} dropped, normals ${normals}")
  endif()
  run(3 "no normals \\(--normals keep\\)" "${DATA}/office1_kinect_organized.pcd"
      "${W}/x.ply" --normals keep --quiet)

elseif(CASE STREQUAL "watertight")
  need_data()
  # The bunny's open base is closed by --watertight (docs/hole-filling.md): no boundary
  # edge, no clash, the points first and unchanged in number; --close-holes N leaves the
  # loops longer than N; the default keeps the base open.
  set(bunny "${DATA}/bunny_34834_normals.ply")
  run(0 "" "${bunny}" "${W}/open.ply" --report "${W}/open.json" --quiet)
  run(0 "holes: [1-9][0-9]* closed" "${bunny}" "${W}/closed.ply" --watertight
      --report "${W}/closed.json" --color-by score)
  check_report("${W}/closed.json" 0.99 0.99)
  json_get(open_edges "${W}/open.json" boundary_edges)
  json_get(edges "${W}/closed.json" boundary_edges)
  json_get(inter "${W}/closed.json" faces_intersecting)
  json_get(points "${W}/closed.json" points)
  json_get(added "${W}/closed.json" run holes added_vertices)
  json_get(left "${W}/closed.json" run holes holes_left)
  json_get(first "${W}/closed.json" run holes first_patch_face)
  json_get(faces "${W}/closed.json" faces)
  math(EXPR expected_points "34834 + ${added}")
  if(open_edges EQUAL 0 OR NOT edges EQUAL 0 OR NOT inter EQUAL 0 OR NOT left EQUAL 0
     OR NOT points EQUAL expected_points OR NOT first LESS faces)
    message(FATAL_ERROR "watertight: boundary ${open_edges} -> ${edges}, intersecting "
                        "${inter}, points ${points} (added ${added}), left ${left}, "
                        "first patch face ${first} of ${faces}")
  endif()
  check_readback("${W}/closed.ply" ${faces})
  run(0 "" "${bunny}" "${W}/small.ply" --close-holes 3 --report "${W}/small.json" --quiet)
  json_get(left "${W}/small.json" run holes holes_left)
  file(READ "${W}/small.json" small)
  if(left LESS 1 OR NOT small MATCHES "\"reason\": \"more edges than the limit\"")
    message(FATAL_ERROR "--close-holes 3: ${left} left, no 'more edges than the limit'")
  endif()
  run(2 "invalid value '0' for --close-holes" "${bunny}" "${W}/x.ply" --close-holes 0)
  run(2 "invalid value 'maybe' for --watertight" "${bunny}" "${W}/x.ply" --watertight=maybe)

elseif(CASE STREQUAL "estimated_normals")
  need_data()
  # Unorganized cloud, its normals thrown away: estimated, oriented globally. Meshing the file's
  # own normals with that mesh as the only sample shows the orientation agrees with them
  # (the mesh is not reversed and its faces agree with the file's normals).
  run(0 "" "${DATA}/kitten.xyz" "${W}/k.ply" --normals estimate --report "${W}/k.json")
  check_report("${W}/k.json" 0.99 0.99)
  json_get(normals "${W}/k.json" run normals)
  json_get(orientation "${W}/k.json" run orientation)
  json_get(scene "${W}/k.json" run orientation_scene)
  if(NOT normals STREQUAL "estimated, oriented globally" OR NOT orientation STREQUAL "global"
     OR NOT scene STREQUAL "outside")
    message(FATAL_ERROR "kitten: normals ${normals}, orientation ${orientation} ${scene}")
  endif()
  run(0 "" "${DATA}/kitten.xyz" "${W}/again.ply" --from-meshes "${W}/k.ply" --report
      "${W}/again.json")
  check_report("${W}/again.json" 0.99 0.99)
  json_get(flipped "${W}/again.json" run flipped_meshes)
  if(NOT flipped EQUAL 0)
    message(FATAL_ERROR "the mesh over estimated normals faces against the file's normals")
  endif()

# ---------------------------------------------------------------- exit codes
elseif(CASE STREQUAL "usage_errors")
  set(O "${W}/o.ply")
  run(2 "missing INPUT and OUTPUT")
  run(2 "missing OUTPUT" "${EXAMPLE}")
  run(2 "unexpected argument" "${EXAMPLE}" "${O}" extra)
  run(2 "unknown option --frobnicate" "${EXAMPLE}" "${O}" --frobnicate)
  run(2 "unknown option -x" "${EXAMPLE}" "${O}" -x)
  run(2 "missing value for --samples" "${EXAMPLE}" "${O}" --samples)
  run(2 "'0' for --samples" "${EXAMPLE}" "${O}" --samples 0)
  run(2 "'-3' for --samples" "${EXAMPLE}" "${O}" --samples -3)
  run(2 "'abc' for --samples" "${EXAMPLE}" "${O}" --samples abc)
  run(2 "'5000' for --samples" "${EXAMPLE}" "${O}" --samples 5000)
  run(2 "'0.1,nan' for --radii" "${EXAMPLE}" "${O}" --radii 0.1,nan)
  run(2 "'0,1' for --radii" "${EXAMPLE}" "${O}" --radii 0,1)
  run(2 "'-0.5' for --radii" "${EXAMPLE}" "${O}" --radii=-0.5)
  run(2 "'inf' for --mls-radius" "${EXAMPLE}" "${O}" --denoise mls --mls-radius inf)
  run(2 "'99999' for --threads" "${EXAMPLE}" "${O}" --threads 99999)
  run(2 "'2' for --normal-k" "${EXAMPLE}" "${O}" --normal-k 2)
  run(2 "'maybe' for --pairs" "${EXAMPLE}" "${O}" --pairs maybe)
  run(2 "'0' for --min-votes" "${EXAMPLE}" "${O}" --min-votes 0)
  run(2 "'voronoi' for --method" "${EXAMPLE}" "${O}" --method voronoi)
  run(2 "'hue' for --color-by" "${EXAMPLE}" "${O}" --color-by hue)
  run(2 "--color-by cell needs --method tiled" "${EXAMPLE}" "${O}" --color-by cell)
  run(2 "--quiet takes no value" "${EXAMPLE}" "${O}" --quiet=yes)
  run(2 "'50' for --tile-points" "${EXAMPLE}" "${O}" --method tiled --tile-points 50)
  run(2 "--tile-points needs --method tiled" "${EXAMPLE}" "${O}" --tile-points 5000)
  run(2 "--samples and --radii apply to --sampler bpa or both" "${EXAMPLE}" "${O}"
      --sampler gp3 --samples 3)
  run(2 "--k applies to" "${EXAMPLE}" "${O}" --sampler bpa --k 50)
  run(2 "--samples or --radii" "${EXAMPLE}" "${O}" --samples 3 --radii 0.1)
  run(2 "--mls-radius needs --denoise mls or auto" "${EXAMPLE}" "${O}" --denoise none
      --mls-radius 0.1)
  run(2 "--method bpa takes no consensus" "${EXAMPLE}" "${O}" --method bpa --pairs off)
  run(2 "--color-by score needs --method consensus" "${EXAMPLE}" "${O}" --method bpa
      --color-by score)
  run(2 "--from-meshes replaces the samplers" "${EXAMPLE}" "${O}" --samples 3
      --from-meshes a.ply)
  run(2 "missing OUTPUT \\(--from-meshes" "${EXAMPLE}" --from-meshes a.ply "${O}")
  run(2 "--quiet and --progress" "${EXAMPLE}" "${O}" --quiet --progress)
  run(2 "unsupported OUTPUT format" "${EXAMPLE}" "${W}/o.stl")
  run(2 "--ascii applies to .ply" "${EXAMPLE}" "${W}/o.obj" --ascii)
  run(2 "--color-by needs .ply" "${EXAMPLE}" "${W}/o.obj" --color-by quality)
  run(2 "directory .*/missing does not exist" "${EXAMPLE}" "${W}/missing/o.ply")
  run(2 "--report .*directory .*/missing does not exist" "${EXAMPLE}" "${O}" --report
      "${W}/missing/r.json")
  file(MAKE_DIRECTORY "${W}/dir.ply")
  run(2 "OUTPUT .*dir.ply is a directory" "${EXAMPLE}" "${W}/dir.ply")
  if(EXISTS "${O}")
    message(FATAL_ERROR "a failed run wrote ${O}")
  endif()
  execute_process(COMMAND "${APP}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "usage: .*exit codes: 0 ok; 2 bad usage")
    message(FATAL_ERROR "--help: ${rc} ${out}")
  endif()

elseif(CASE STREQUAL "input_errors")
  set(O "${W}/o.ply")
  run(3 "cannot open .*nonexistent.ply" "${W}/nonexistent.ply" "${O}")
  file(WRITE "${W}/cloud.txt" "0 0 0\n")
  run(3 "unsupported input format" "${W}/cloud.txt" "${O}")
  file(WRITE "${W}/bad.ply" "this is not a ply file\n")
  run(3 "bad.ply: not a PLY file" "${W}/bad.ply" "${O}")
  file(WRITE "${W}/bad.pcd" "garbage\n")
  run(3 "bad.pcd:1: PCD header: not a PCD file" "${W}/bad.pcd" "${O}")
  file(WRITE "${W}/bad.xyz" "0 0 0 0 0 1\n1 0 0 0 0\n")
  run(3 "bad.xyz:2: 5 numbers, expected 6" "${W}/bad.xyz" "${O}")
  file(WRITE "${W}/nan.xyz" "nan 0 0\n0 inf 0\n")
  run(3 "no point with finite coordinates" "${W}/nan.xyz" "${O}")
  file(WRITE "${W}/two.xyz" "0 0 0\n1 0 0\n")
  run(3 "only 2 finite points" "${W}/two.xyz" "${O}")
  file(WRITE "${W}/badn.xyz" "0 0 0 0 0 1\n1 0 0 0 0 0\n0 1 0 0 0 1\n")
  run(3 "1 of 3 normals are NaN or zero \\(--normals keep\\)" "${W}/badn.xyz" "${O}"
      --normals keep)
  run(3 "cannot open .*nomesh.ply" "${EXAMPLE}" "${O}" --from-meshes "${W}/nomesh.ply")
  run(3 "bad.xyz: unsupported mesh format" "${EXAMPLE}" "${O}" --from-meshes "${W}/bad.xyz")

elseif(CASE STREQUAL "no_mesh")
  # Points far apart for the ball given: no triangle, exit 4, no OUTPUT written.
  file(WRITE "${W}/sparse.xyz" "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n")
  run(4 "no mesh produced from .*sparse.xyz \\(4 points" "${W}/sparse.xyz" "${W}/o.ply"
      --method bpa --radii 0.01)
  run(4 "no mesh produced" "${W}/sparse.xyz" "${W}/o.ply" --sampler bpa --radii 0.01,0.02)
  if(EXISTS "${W}/o.ply")
    message(FATAL_ERROR "no mesh, yet OUTPUT was written")
  endif()

else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()

/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The pipeline's report as JSON: the mesh report's members, then the "run" section.
 */
#include <pcl_consensus/atomic_file.h>
#include <pcl_consensus/pipeline.h>

#include "report/json_writer.h"

#include <sstream>

namespace pcl_consensus {

void
writeJson(std::ostream& out, const PipelineReport& report, int indent)
{
  detail::JsonWriter w(out, indent);
  const PipelineRunInfo& run = report.run;
  w.begin();
  detail::writeMeshReportMembers(w, report.mesh);
  w.begin("run");
  w.field("input", run.input);
  w.field("output", run.output);
  w.field("method", run.method);
  if (!run.sampler.empty())
    w.field("sampler", run.sampler);
  if (!run.score.empty())
    w.field("score", run.score);
  w.field("points_in_file", run.points_in_file);
  w.field("dropped_non_finite", run.dropped_non_finite);
  w.field("normals", run.normals);
  w.field("orientation", run.orientation);
  if (run.orientation == "global") {
    w.field("orientation_scene", run.orientation_scene);
    w.field("orientation_regions", run.orientation_regions);
    w.field("orientation_regions_flipped", run.orientation_flipped);
  }
  w.field("outliers_left_out", run.outliers_left_out);
  w.field("denoise_requested", std::string(toString(run.denoise_requested)));
  w.field("denoise", std::string(toString(run.denoise)));
  if (run.layers_measured) {
    w.field("layer_ratio", run.layer_ratio);
    w.field("layer_thickness", run.layer_thickness);
  }
  if (run.denoise == DenoiseMode::Mls) {
    w.field("mls_radius", run.mls_radius);
    w.field("mls_points_moved", run.mls_points_moved);
  }
  if (run.denoise == DenoiseMode::Depth) {
    w.field("depth_step", run.depth_step);
    w.field("depth_points_moved", run.depth_points_moved);
    w.field("depth_mean_shift", run.depth_mean_shift);
  }
  if (run.meshes > 0) {
    w.field("meshes", run.meshes);
    w.field("mesh_triangles", run.matched.triangles_in);
    w.field("dropped_unmatched", run.matched.dropped_unmatched);
    w.field("dropped_degenerate", run.matched.dropped_degenerate);
    w.field("flipped_meshes", run.matched.flipped_meshes);
  }
  if (run.cells > 0)
    w.field("cells", run.cells);
  if (run.ball_pivoting)
    w.field("overfull_pivots", run.overfull_pivots);
  if (run.holes_filled) {
    const HoleFillingReport& h = run.holes;
    w.begin("holes");
    w.field("holes_closed", h.holes_closed);
    w.field("holes_left", h.holes_left);
    w.field("added_vertices", h.added_vertices);
    w.field("patch_faces", h.patch_faces);
    w.field("patch_area", h.patch_area);
    w.field("first_patch_face", h.first_patch_face);
    w.field("removed_faces", h.removed_faces);
    w.begin("left"); // loop index → why it stays open
    for (std::size_t i = 0; i < h.loops.size(); ++i)
      if (!h.loops[i].closed) {
        w.begin(std::to_string(i).c_str());
        w.field("edges", h.loops[i].edges);
        w.field("length", h.loops[i].length);
        w.field("reason", h.loops[i].reason);
        w.end();
      }
    w.end();
    w.end();
  }
  w.field("seed", static_cast<std::size_t>(run.seed));
  w.end();
  w.end();
  if (indent > 0)
    out << '\n';
}

std::string
summaryLine(const PipelineReport& report)
{
  std::string line = summaryLine(report.mesh);
  const PipelineRunInfo& run = report.run;
  const std::size_t time = line.rfind(", ");
  if (!report.mesh.error.empty() || time == std::string::npos)
    return line;
  std::string what;
  if (!run.orientation.empty() && run.orientation != "input")
    what = ", orientation " + run.orientation;
  if (run.orientation == "global")
    what += " " + run.orientation_scene + " (" + std::to_string(run.orientation_flipped)
            + " of " + std::to_string(run.orientation_regions) + " regions flipped)";
  if (run.outliers_left_out > 0)
    what += ", " + std::to_string(run.outliers_left_out) + " outliers left out";
  return line.insert(time, what);
}

std::string
toJson(const PipelineReport& report, int indent)
{
  std::ostringstream s;
  writeJson(s, report, indent);
  return s.str();
}

bool
saveJson(const std::string& path, const PipelineReport& report, std::string& error)
{
  return writeFileAtomically(path, toJson(report), error);
}

} // namespace pcl_consensus

/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "mesh_app_output.h"

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/face_values.h>

#include <vector>

namespace pcl_consensus {
namespace app {

bool
writeMeshOutput(const MeshAppOptions& o, const PipelineResult& r,
                const std::atomic<bool>* cancel, std::string& error)
{
  MeshWriteOptions wo;
  wo.ascii = o.ascii;
  std::vector<float> values;
  if (o.color_by) {
    values = computeFaceValues(*o.color_by, *r.cloud, r.triangles, r.scores, r.origins,
                               r.report.run.cells);
    wo.face_values = &values;
    wo.face_colors = true;
  }
  wo.cancel = cancel;
  return writeMesh(o.output, *r.cloud, r.triangles, wo, error);
}

bool
finishReport(const MeshAppOptions& o, PipelineReport& report, double read_seconds,
             double write_seconds, std::string& error)
{
  auto& stages = report.mesh.stage_seconds;
  stages.insert(stages.begin(), {"read", read_seconds});
  stages.emplace_back("write", write_seconds);
  report.mesh.peak_memory_bytes = peakMemoryBytes();
  report.run.output = o.output;
  if (o.report.empty() || saveJson(o.report, report, error))
    return true;
  error = "cannot write --report: " + error;
  return false;
}

} // namespace app
} // namespace pcl_consensus

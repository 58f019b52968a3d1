/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/mesh_messages.h>

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/face_values.h>

#include <cstring>

namespace pcl_consensus_ros {

void
toPolygonMesh(const pcl_consensus::PipelineResult& result, const std_msgs::Header& header,
              pcl_msgs::PolygonMesh& mesh)
{
  using sensor_msgs::PointField;
  mesh.header = header;
  sensor_msgs::PointCloud2& c = mesh.cloud;
  c.header = header;
  static const char* const names[7]
    = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "index"};
  c.fields.resize(7);
  for (std::uint32_t i = 0; i < 7; ++i) {
    c.fields[i].name = names[i];
    c.fields[i].offset = 4 * i;
    c.fields[i].datatype = i < 6 ? PointField::FLOAT32 : PointField::UINT32;
    c.fields[i].count = 1;
  }
  const std::size_t n = result.cloud ? result.cloud->size() : 0;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(n);
  c.is_bigendian = false;
  c.point_step = 28;
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.data.resize(std::size_t(c.row_step));
  for (std::size_t i = 0; i < n; ++i) {
    const pcl::PointNormal& p = (*result.cloud)[i];
    const float v[6] = {p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z};
    std::uint8_t* out = c.data.data() + i * 28;
    std::memcpy(out, v, sizeof(v));
    const std::uint32_t index = i < result.kept_indices.size()
                                  ? result.kept_indices[i]
                                  : static_cast<std::uint32_t>(i);
    std::memcpy(out + 24, &index, 4);
  }
  mesh.polygons.resize(result.triangles.size());
  for (std::size_t f = 0; f < result.triangles.size(); ++f) {
    const auto& t = result.triangles[f];
    mesh.polygons[f].vertices.assign(t.v.begin(), t.v.end());
  }
}

void
toShapeMesh(const pcl_consensus::PipelineResult& result, shape_msgs::Mesh& mesh)
{
  const std::size_t n = result.cloud ? result.cloud->size() : 0;
  mesh.vertices.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const pcl::PointNormal& p = (*result.cloud)[i];
    mesh.vertices[i].x = p.x;
    mesh.vertices[i].y = p.y;
    mesh.vertices[i].z = p.z;
  }
  mesh.triangles.resize(result.triangles.size());
  for (std::size_t f = 0; f < result.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      mesh.triangles[f].vertex_indices[k] = result.triangles[f].v[k];
}

void
toMarker(const pcl_consensus::PipelineResult& result, const std_msgs::Header& header,
         visualization_msgs::Marker& marker)
{
  marker.header = header;
  marker.ns = "pcl_consensus";
  marker.id = 0;
  marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
  marker.action = visualization_msgs::Marker::ADD;
  marker.pose.orientation.w = 1.0;
  marker.scale.x = marker.scale.y = marker.scale.z = 1.0;
  marker.color.r = marker.color.g = marker.color.b = marker.color.a = 1.0f;
  marker.lifetime = ros::Duration(0);
  marker.frame_locked = false;
  marker.points.clear();
  marker.colors.clear();
  if (!result.cloud)
    return;
  const std::vector<float> values = pcl_consensus::computeFaceValues(
    pcl_consensus::FaceValue::Score, *result.cloud, result.triangles, result.scores,
    result.origins, result.report.run.cells);
  marker.points.resize(3 * result.triangles.size());
  marker.colors.resize(3 * result.triangles.size());
  for (std::size_t f = 0; f < result.triangles.size(); ++f) {
    unsigned char rgb[3];
    pcl_consensus::valueToColor(values[f], rgb);
    std_msgs::ColorRGBA color;
    color.r = rgb[0] / 255.0f;
    color.g = rgb[1] / 255.0f;
    color.b = rgb[2] / 255.0f;
    color.a = 1.0f;
    for (int k = 0; k < 3; ++k) {
      const pcl::PointNormal& p = (*result.cloud)[result.triangles[f].v[k]];
      geometry_msgs::Point& q = marker.points[3 * f + k];
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
      marker.colors[3 * f + k] = color;
    }
  }
}

} // namespace pcl_consensus_ros

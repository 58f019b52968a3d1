/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/parameters.h>

#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <sstream>

namespace pcl_consensus_ros {
namespace {

/** The text pcl_consensus_mesh would get on its command line for \a v. */
bool
toOptionText(XmlRpc::XmlRpcValue& v, std::string& text)
{
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      text = static_cast<bool>(v) ? "on" : "off";
      return true;
    case XmlRpc::XmlRpcValue::TypeInt:
      text = std::to_string(static_cast<int>(v));
      return true;
    case XmlRpc::XmlRpcValue::TypeDouble: {
      std::ostringstream s;
      s.precision(17);
      s << static_cast<double>(v);
      text = s.str();
      return true;
    }
    case XmlRpc::XmlRpcValue::TypeString:
      text = static_cast<std::string>(v);
      return true;
    case XmlRpc::XmlRpcValue::TypeArray: {
      text.clear();
      for (int i = 0; i < v.size(); ++i) {
        std::string item;
        if (!toOptionText(v[i], item) || v[i].getType() == XmlRpc::XmlRpcValue::TypeArray)
          return false;
        text += (i ? "," : "") + item;
      }
      return true;
    }
    default:
      return false;
  }
}

bool
toNumber(XmlRpc::XmlRpcValue& v, double& out)
{
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
    out = static_cast<int>(v);
  else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    out = static_cast<double>(v);
  else
    return false;
  return true;
}

} // namespace

bool
readNodeParameters(const ros::NodeHandle& private_nh, NodeParameters& params,
                   std::string& error)
{
  for (const pcl_consensus::PipelineOptionSpec& spec :
       pcl_consensus::pipelineOptionSpecs()) {
    std::string name = spec.name;
    for (char& c : name)
      if (c == '-')
        c = '_';
    XmlRpc::XmlRpcValue value;
    if (!private_nh.getParam(name, value))
      continue;
    std::string text;
    if (!toOptionText(value, text)) {
      error = "~" + name + ": expected " + (*spec.value ? spec.value : "a value");
      return false;
    }
    if (!pcl_consensus::setPipelineOption(params.options, name, text, error, "~" + name))
      return false;
  }
  if (!pcl_consensus::validatePipelineOptions(params.options, false, error))
    return false;

  XmlRpc::XmlRpcValue value;
  if (private_nh.getParam("max_points", value)) {
    if (value.getType() != XmlRpc::XmlRpcValue::TypeInt || static_cast<int>(value) < 0) {
      error = "~max_points: expected an integer >= 0 (0 = no limit)";
      return false;
    }
    params.max_points = static_cast<std::size_t>(static_cast<int>(value));
  }
  if (private_nh.getParam("sensor_origin", value)) {
    double xyz[3];
    bool ok = value.getType() == XmlRpc::XmlRpcValue::TypeArray && value.size() == 3;
    for (int i = 0; ok && i < 3; ++i)
      ok = toNumber(value[i], xyz[i]) && std::isfinite(xyz[i]);
    if (!ok) {
      error = "~sensor_origin: expected [x, y, z] (three finite numbers)";
      return false;
    }
    params.sensor_origin = Eigen::Vector3f(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  }
  if (private_nh.getParam("report", value)) {
    const std::string level
      = value.getType() == XmlRpc::XmlRpcValue::TypeString ? std::string(value) : "";
    if (level == "none")
      params.report = pcl_consensus::ReportLevel::None;
    else if (level == "summary")
      params.report = pcl_consensus::ReportLevel::Summary;
    else if (level == "full")
      params.report = pcl_consensus::ReportLevel::Full;
    else {
      error = "~report: expected none, summary or full";
      return false;
    }
  }
  return true;
}

} // namespace pcl_consensus_ros

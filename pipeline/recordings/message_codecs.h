// The sensor messages of a recording decoded from their serialized bytes: ROS 1 serialization
// (through Debian's roscpp_serialization and the sensor_msgs / tf2_msgs types) or ROS 2 CDR
// (read here, little- or big-endian), into the rosbridge stage's decoded forms, so that a recorded
// image becomes a frame exactly as a live one does.
#pragma once

#include "core/result.h"
#include "transport/ros_messages.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace gw::recordings {

// One edge of the transform tree: the pose of `child` in `parent`.
struct Transform {
  std::string parent, child;
  double stampS = 0;
  Eigen::Isometry3d parentFromChild = Eigen::Isometry3d::Identity();
};

// `encoding` is "ros1" or "cdr"; `what` names the file and the record in errors.
// Image and CompressedImage (jpeg, png) alike.
Result<transport::RosImage> decodeImageMessage(const std::string& encoding, bool compressed,
                                          const std::string& bytes, const std::string& what);
Result<transport::RosCameraInfo> decodeCameraInfoMessage(const std::string& encoding,
                                                    const std::string& bytes,
                                                    const std::string& what);
// The cloud with its header's frame id and stamp (in header.stamp, microseconds as PCL keeps it).
Result<pcl::PCLPointCloud2> decodeCloudMessage(const std::string& encoding,
                                               const std::string& bytes, const std::string& what);
// tf2_msgs/TFMessage.
Result<std::vector<Transform>> decodeTransformsMessage(const std::string& encoding,
                                                       const std::string& bytes,
                                                       const std::string& what);

}  // namespace gw::recordings

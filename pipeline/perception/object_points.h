// Each object's surface points from a perceived frame: the mask's points in the robot base frame,
// voxel-sampled per object, labelled with the object's label. What perceive writes as
// objects_base.pcd and the workbench hands the verifier in memory (document/scene_state.cpp):
// the shapes its collision, grasp and support checks judge (plan/collision.h, physical.h).
#pragma once

#include "perception/perception.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace gw::perception {

inline constexpr double kObjectPointLeafM = 0.01;  // as the exported cloud's voxel

// The first point met in each voxel of `leaf` per object, in image-row order.
pcl::PointCloud<pcl::PointXYZL> objectPoints(const PerceptionResult& result, double leaf = kObjectPointLeafM);

}  // namespace gw::perception

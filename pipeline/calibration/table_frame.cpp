#include "calibration/table_frame.h"

#include "preprocess/preprocess.h"

#include <cmath>

namespace gw::calibration {

Result<TableFrame> tableFrameFromPlane(const Eigen::Vector4d& planeCamera) {
  Eigen::Vector3d n = planeCamera.head<3>();
  double d = planeCamera[3];
  const double norm = n.norm();
  if (!(norm > 1e-9) || !planeCamera.allFinite()) return makeError("table frame: the plane has no normal");
  n /= norm;
  d /= norm;
  if (d < 0) {  // the camera (the origin) on the positive side: the normal points up towards it
    n = -n;
    d = -d;
  }
  if (d < 0.01) return makeError("table frame: the camera lies in the support plane (less than 1 cm from it)");
  TableFrame t;
  t.planeCamera = Eigen::Vector4d(n.x(), n.y(), n.z(), d);
  t.cameraHeightM = d;
  // x: the optical axis projected onto the plane; when the camera looks straight down, the
  // image's up direction (-y) projected instead.
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - n * n.z();
  if (x.norm() < 0.05) x = -Eigen::Vector3d::UnitY() - n * (-n.y());
  x.normalize();
  const Eigen::Vector3d y = n.cross(x);
  Eigen::Matrix3d baseToCamera;  // the base axes in camera coordinates
  baseToCamera.col(0) = x;
  baseToCamera.col(1) = y;
  baseToCamera.col(2) = n;
  const Eigen::Vector3d origin = -d * n - kTableFrameCameraY * y;  // right of the camera's foot on the plane
  Eigen::Isometry3d baseInCamera = Eigen::Isometry3d::Identity();
  baseInCamera.linear() = baseToCamera;
  baseInCamera.translation() = origin;
  t.cameraToBase = baseInCamera.inverse();
  return t;
}

Result<TableFrame> tableFrameFromFrame(const Frame& frame) {
  Frame copy = frame;  // removeGroundRansac marks the removed points in the frame it is given
  copy.xyz = frame.xyz.clone();
  auto ground = preprocess::removeGroundRansac(copy);
  if (!ground) return makeError(frame.source + ": table frame: " + ground.error());
  auto t = tableFrameFromPlane(ground->plane);
  if (!t) return makeError(frame.source + ": " + t.error());
  return t;
}

}  // namespace gw::calibration

// The analytic shapes a synthetic work cell is made of (boxes, cylinders, capsules), each placed
// in the robot base frame, and their exact ray intersections.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace gw::worldgen {

enum class ShapeKind { Box, Cylinder, Capsule };

struct Shape {
  ShapeKind kind = ShapeKind::Box;
  // Box and Cylinder: the shape's own frame in the base frame (a box is centred on its origin
  // with half sizes `half`; a cylinder's axis is its z, centred, radius `radius`, from -halfLength
  // to +halfLength). Capsule: the segment a-b in the base frame with radius `radius`.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  double radius = 0, halfLength = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  Eigen::Vector3d colour{0.5, 0.5, 0.5};  // linear RGB in [0, 1]

  static Shape box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, const Eigen::Vector3d& colour);
  static Shape cylinder(const Eigen::Isometry3d& pose, double radius, double length, const Eigen::Vector3d& colour);
  static Shape capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const Eigen::Vector3d& colour);

  Shape transformed(const Eigen::Isometry3d& t) const;  // the same shape moved by t (base frame)
  // A sphere that holds the whole shape, for culling.
  Eigen::Vector3d boundCentre() const;
  double boundRadius() const;
  // Lowest and highest points of the shape (z of the base frame).
  double minZ() const;
  double maxZ() const;
};

struct Hit {
  double t = 0;  // distance along the unit ray direction
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward, base frame
};

// The nearest hit with t > tMin, if any. `dir` must be a unit vector.
std::optional<Hit> intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                             double tMin = 1e-6);

}  // namespace gw::worldgen

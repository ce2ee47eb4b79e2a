// worldgen's analytic shapes and the Panda hand's boxes as Bullet collision shapes: one compound
// per body (an object, the table, the hand), its children placed in the body's own frame. Only
// the physics stage's sources include this header (it names Bullet types).
#pragma once

#include "worldgen/shapes.h"

#include <btBulletCollisionCommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <vector>

namespace gw::physics {

// Collision margins: Bullet keeps box and cylinder shapes exact with rounded edges of this
// radius (its default of 4 cm would round a 1 cm finger pad away).
inline constexpr double kShapeMargin = 0.001;

btTransform toBullet(const Eigen::Isometry3d& t);
Eigen::Isometry3d fromBullet(const btTransform& t);
inline btVector3 toBullet(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d fromBullet(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// The frame a shape's Bullet primitive sits in (base frame): a box's or cylinder's own pose, a
// capsule's centre with z along a-b.
Eigen::Isometry3d primitiveFrame(const worldgen::Shape& shape);
double shapeVolume(const worldgen::Shape& shape);

// A body: a compound of primitives in the body's frame, owning them.
class BodyShape {
 public:
  // `shapes` in the base frame; `bodyFrame` the body's frame in the base frame at that moment.
  BodyShape(const std::vector<worldgen::Shape>& shapes, const Eigen::Isometry3d& bodyFrame);
  // Boxes given in the body's own frame (the hand's palm and pads in the tool frame).
  struct LocalBox {
    Eigen::Vector3d centre, half;
  };
  explicit BodyShape(const std::vector<LocalBox>& boxes);
  BodyShape(const BodyShape&) = delete;
  BodyShape& operator=(const BodyShape&) = delete;

  btCompoundShape* compound() { return compound_.get(); }
  std::size_t children() const { return primitives_.size(); }
  double volume() const { return volume_; }
  const std::vector<double>& childVolumes() const { return childVolumes_; }

 private:
  void add(std::unique_ptr<btCollisionShape> primitive, const Eigen::Isometry3d& local, double volume);
  std::unique_ptr<btCompoundShape> compound_;
  std::vector<std::unique_ptr<btCollisionShape>> primitives_;
  std::vector<double> childVolumes_;
  double volume_ = 0;
};

}  // namespace gw::physics

#include "physics/bullet_shapes.h"

#include <cmath>

namespace gw::physics {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

btTransform toBullet(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  btMatrix3x3 basis(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
  return btTransform(basis, toBullet(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d fromBullet(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = b[r][c];
  out.translation() = fromBullet(t.getOrigin());
  return out;
}

Eigen::Isometry3d primitiveFrame(const worldgen::Shape& s) {
  if (s.kind != worldgen::ShapeKind::Capsule) return s.pose;
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.translation() = (s.a + s.b) / 2;
  const Eigen::Vector3d axis = s.b - s.a;
  if (axis.norm() > 1e-9)
    f.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
  return f;
}

double shapeVolume(const worldgen::Shape& s) {
  switch (s.kind) {
    case worldgen::ShapeKind::Box: return 8 * s.half.x() * s.half.y() * s.half.z();
    case worldgen::ShapeKind::Cylinder: return kPi * s.radius * s.radius * 2 * s.halfLength;
    case worldgen::ShapeKind::Capsule:
      return kPi * s.radius * s.radius * (s.b - s.a).norm() + 4.0 / 3.0 * kPi * std::pow(s.radius, 3);
  }
  return 0;
}

BodyShape::BodyShape(const std::vector<worldgen::Shape>& shapes, const Eigen::Isometry3d& bodyFrame)
    : compound_(std::make_unique<btCompoundShape>(true, static_cast<int>(shapes.size()))) {
  const Eigen::Isometry3d toBody = bodyFrame.inverse();
  for (const auto& s : shapes) {
    std::unique_ptr<btCollisionShape> p;
    switch (s.kind) {
      case worldgen::ShapeKind::Box: p = std::make_unique<btBoxShape>(toBullet(s.half)); break;
      case worldgen::ShapeKind::Cylinder:
        p = std::make_unique<btCylinderShapeZ>(btVector3(s.radius, s.radius, s.halfLength));
        break;
      case worldgen::ShapeKind::Capsule: {
        const double length = (s.b - s.a).norm();
        if (length < 1e-9) p = std::make_unique<btSphereShape>(s.radius);
        else p = std::make_unique<btCapsuleShapeZ>(s.radius, length);
        break;
      }
    }
    if (s.kind != worldgen::ShapeKind::Capsule) p->setMargin(kShapeMargin);
    add(std::move(p), toBody * primitiveFrame(s), shapeVolume(s));
  }
}

BodyShape::BodyShape(const std::vector<LocalBox>& boxes)
    : compound_(std::make_unique<btCompoundShape>(true, static_cast<int>(boxes.size()))) {
  for (const auto& b : boxes) {
    auto p = std::make_unique<btBoxShape>(toBullet(b.half));
    p->setMargin(kShapeMargin);
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translation() = b.centre;
    add(std::move(p), local, 8 * b.half.x() * b.half.y() * b.half.z());
  }
}

void BodyShape::add(std::unique_ptr<btCollisionShape> primitive, const Eigen::Isometry3d& local, double volume) {
  compound_->addChildShape(toBullet(local), primitive.get());
  primitives_.push_back(std::move(primitive));
  childVolumes_.push_back(volume);
  volume_ += volume;
}

}  // namespace gw::physics

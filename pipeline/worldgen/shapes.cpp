#include "worldgen/shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::worldgen {

Shape Shape::box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, const Eigen::Vector3d& colour) {
  Shape s;
  s.kind = ShapeKind::Box;
  s.pose = pose;
  s.half = size / 2;
  s.colour = colour;
  return s;
}

Shape Shape::cylinder(const Eigen::Isometry3d& pose, double radius, double length, const Eigen::Vector3d& colour) {
  Shape s;
  s.kind = ShapeKind::Cylinder;
  s.pose = pose;
  s.radius = radius;
  s.halfLength = length / 2;
  s.colour = colour;
  return s;
}

Shape Shape::capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const Eigen::Vector3d& colour) {
  Shape s;
  s.kind = ShapeKind::Capsule;
  s.a = a;
  s.b = b;
  s.radius = radius;
  s.colour = colour;
  return s;
}

Shape Shape::transformed(const Eigen::Isometry3d& t) const {
  Shape s = *this;
  s.pose = t * pose;
  s.a = t * a;
  s.b = t * b;
  return s;
}

Eigen::Vector3d Shape::boundCentre() const {
  return kind == ShapeKind::Capsule ? Eigen::Vector3d((a + b) / 2) : Eigen::Vector3d(pose.translation());
}

double Shape::boundRadius() const {
  switch (kind) {
    case ShapeKind::Box: return half.norm();
    case ShapeKind::Cylinder: return std::hypot(radius, halfLength);
    case ShapeKind::Capsule: return (b - a).norm() / 2 + radius;
  }
  return 0;
}

double Shape::minZ() const {
  if (kind == ShapeKind::Capsule) return std::min(a.z(), b.z()) - radius;
  const Eigen::Matrix3d r = pose.linear();
  if (kind == ShapeKind::Box) return pose.translation().z() - (r.row(2).cwiseAbs().transpose().cwiseProduct(half)).sum();
  const double axisZ = std::fabs(r(2, 2));
  return pose.translation().z() - axisZ * halfLength - radius * std::sqrt(std::max(0.0, 1 - axisZ * axisZ));
}

double Shape::maxZ() const {
  if (kind == ShapeKind::Capsule) return std::max(a.z(), b.z()) + radius;
  const double centre = pose.translation().z();
  return 2 * centre - minZ();
}

namespace {

std::optional<Hit> hitBox(const Shape& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin) {
  // The ray in the shape's frame, as pose.inverse() * origin computes it without building the
  // inverse transform per ray (the renderer's hottest line).
  const Eigen::Matrix3d rt = s.pose.linear().transpose();
  const Eigen::Vector3d o = rt * origin + (-(rt * s.pose.translation())), d = rt * dir;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int axis0 = 0, axis1 = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (std::fabs(o[i]) > s.half[i]) return std::nullopt;
      continue;
    }
    double a = (-s.half[i] - o[i]) / d[i], b = (s.half[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    if (a > t0) t0 = a, axis0 = i;
    if (b < t1) t1 = b, axis1 = i;
    if (t0 > t1) return std::nullopt;
  }
  double t = t0;
  int axis = axis0;
  if (t <= tMin) t = t1, axis = axis1;
  if (t <= tMin) return std::nullopt;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const double p = o[axis] + t * d[axis];
  n[axis] = p > 0 ? 1 : -1;
  return Hit{t, s.pose.linear() * n};
}

std::optional<Hit> hitCylinder(const Shape& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin) {
  // The ray in the shape's frame, as pose.inverse() * origin computes it without building the
  // inverse transform per ray (the renderer's hottest line).
  const Eigen::Matrix3d rt = s.pose.linear().transpose();
  const Eigen::Vector3d o = rt * origin + (-(rt * s.pose.translation())), d = rt * dir;
  std::optional<Hit> best;
  auto keep = [&](double t, const Eigen::Vector3d& nLocal) {
    if (t > tMin && (!best || t < best->t)) best = Hit{t, s.pose.linear() * nLocal};
  };
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-14) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - s.radius * s.radius;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double root = std::sqrt(disc);
      for (double t : {(-b - root) / a, (-b + root) / a}) {
        const Eigen::Vector3d p = o + t * d;
        if (std::fabs(p.z()) <= s.halfLength) keep(t, Eigen::Vector3d(p.x(), p.y(), 0).normalized());
      }
    }
  }
  if (std::fabs(d.z()) > 1e-12)
    for (double cap : {-s.halfLength, s.halfLength}) {
      const double t = (cap - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() <= s.radius * s.radius) keep(t, Eigen::Vector3d(0, 0, cap > 0 ? 1 : -1));
    }
  return best;
}

// Ray against a capsule (a swept sphere), after Inigo Quilez's closed form.
std::optional<Hit> hitCapsule(const Shape& s, const Eigen::Vector3d& ro, const Eigen::Vector3d& rd, double tMin) {
  const Eigen::Vector3d ba = s.b - s.a, oa = ro - s.a;
  const double baba = ba.dot(ba), bard = ba.dot(rd), baoa = ba.dot(oa), rdoa = rd.dot(oa), oaoa = oa.dot(oa);
  const double r = s.radius;
  auto normalAt = [&](double t) {
    const Eigen::Vector3d p = ro + t * rd;
    const double h = std::clamp((p - s.a).dot(ba) / baba, 0.0, 1.0);
    return Eigen::Vector3d((p - s.a - h * ba) / r);
  };
  const double a = baba - bard * bard;
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - r * r * baba;
  double h = b * b - a * c;
  if (a > 1e-14 && h >= 0) {
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba && t > tMin) return Hit{t, normalAt(t)};
  }
  // The end spheres.
  std::optional<Hit> best;
  for (const Eigen::Vector3d& centre : {s.a, s.b}) {
    const Eigen::Vector3d oc = ro - centre;
    const double bb = oc.dot(rd), cc = oc.dot(oc) - r * r;
    h = bb * bb - cc;
    if (h < 0) continue;
    const double root = std::sqrt(h);
    for (double t : {-bb - root, -bb + root})
      if (t > tMin && (!best || t < best->t)) {
        best = Hit{t, ((ro + t * rd) - centre) / r};
        break;
      }
  }
  return best;
}

}  // namespace

std::optional<Hit> intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin) {
  switch (shape.kind) {
    case ShapeKind::Box: return hitBox(shape, origin, dir, tMin);
    case ShapeKind::Cylinder: return hitCylinder(shape, origin, dir, tMin);
    case ShapeKind::Capsule: return hitCapsule(shape, origin, dir, tMin);
  }
  return std::nullopt;
}

}  // namespace gw::worldgen

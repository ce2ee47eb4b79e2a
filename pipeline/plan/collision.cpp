#include "plan/collision.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <optional>
#include <unordered_set>

namespace gw::plan {

using Model = fcl::BVHModel<fcl::OBBRSSd>;

namespace {


// One cube of side `voxel` around each point, twelve triangles each.
std::shared_ptr<Model> cubeModel(const std::vector<Eigen::Vector3d>& points, double voxel) {
  auto model = std::make_shared<Model>();
  std::vector<fcl::Vector3d> vertices;
  std::vector<fcl::Triangle> triangles;
  vertices.reserve(points.size() * 8);
  triangles.reserve(points.size() * 12);
  const double h = voxel / 2;
  // Corners: bit 0 x, bit 1 y, bit 2 z. Faces as two triangles each.
  static constexpr std::array<std::array<int, 3>, 12> kFaces = {{{0, 1, 3}, {0, 3, 2},
                                                                 {4, 6, 7}, {4, 7, 5},
                                                                 {0, 4, 5}, {0, 5, 1},
                                                                 {2, 3, 7}, {2, 7, 6},
                                                                 {0, 2, 6}, {0, 6, 4},
                                                                 {1, 5, 7}, {1, 7, 3}}};
  for (const auto& p : points) {
    const auto first = static_cast<int>(vertices.size());
    for (int c = 0; c < 8; ++c)
      vertices.emplace_back(p.x() + ((c & 1) ? h : -h), p.y() + ((c & 2) ? h : -h),
                            p.z() + ((c & 4) ? h : -h));
    for (const auto& f : kFaces)
      triangles.emplace_back(static_cast<std::size_t>(first + f[0]),
                             static_cast<std::size_t>(first + f[1]),
                             static_cast<std::size_t>(first + f[2]));
  }
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return model;
}

Eigen::AlignedBox3d boundsOf(const std::vector<Eigen::Vector3d>& points, double grow) {
  Eigen::AlignedBox3d b;
  for (const auto& p : points) b.extend(p);
  if (!b.isEmpty()) {
    b.min().array() -= grow;
    b.max().array() += grow;
  }
  return b;
}

Eigen::AlignedBox3d transformed(const Eigen::AlignedBox3d& b, const Eigen::Isometry3d& t) {
  Eigen::AlignedBox3d out;
  for (int c = 0; c < 8; ++c)
    out.extend(t * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  return out;
}

double gap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const Eigen::Vector3d d =
      (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(Eigen::Vector3d::Zero());
  return d.norm();
}

// A voxel grid's key, for "is this cloud point an object's".
struct VoxelKey {
  std::int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelHash {
  std::size_t operator()(const VoxelKey& k) const {
    return static_cast<std::size_t>(k.x * 73856093) ^ static_cast<std::size_t>(k.y * 19349663) ^
           static_cast<std::size_t>(k.z * 83492791);
  }
};
VoxelKey keyOf(const Eigen::Vector3d& p, double voxel) {
  return {static_cast<std::int64_t>(std::floor(p.x() / voxel)),
          static_cast<std::int64_t>(std::floor(p.y() / voxel)),
          static_cast<std::int64_t>(std::floor(p.z() / voxel))};
}

}  // namespace

const char* handPartName(HandPart part) {
  switch (part) {
    case HandPart::Palm: return "palm";
    case HandPart::LeftFinger: return "left finger";
    case HandPart::RightFinger: return "right finger";
    case HandPart::Held: return "held object";
  }
  return "hand";
}

bool AllowedContacts::allows(HandPart part, int body) const {
  if (part == HandPart::LeftFinger || part == HandPart::RightFinger) return body == fingers;
  if (part == HandPart::Held) return std::find(held.begin(), held.end(), body) != held.end();
  return false;
}

std::string bodyName(const Scene& scene, int body) {
  if (body >= 0 && static_cast<std::size_t>(body) < scene.objects.size())
    return scene.objects[static_cast<std::size_t>(body)].name;
  if (body == kBodyTable) return "the table";
  return "scene points";
}

struct CollisionWorld::Impl {
  struct Body {
    int tag = kBodyNone;
    std::shared_ptr<Model> model;
    Eigen::AlignedBox3d bounds;           // scene frame, the cubes included
    std::vector<Eigen::Vector3d> points;  // scene frame
  };
  double voxel = 0.01;
  std::optional<Eigen::Vector4d> plane;
  std::vector<Body> objects;  // one per scene object, empty model when it has no points
  Body clutter;
};

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}
CollisionWorld::~CollisionWorld() = default;

std::shared_ptr<const CollisionWorld> CollisionWorld::build(const Scene& scene, const Box& region,
                                                            double voxel, double tableBand) {
  std::shared_ptr<CollisionWorld> w(new CollisionWorld());
  Impl& m = *w->impl_;
  m.voxel = voxel > 0 ? voxel : 0.01;
  m.plane = scene.tablePlane;
  std::unordered_set<VoxelKey, VoxelHash> owned;
  m.objects.resize(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    Impl::Body& b = m.objects[i];
    b.tag = static_cast<int>(i);
    for (const auto& p : scene.objects[i].points)
      if (p.allFinite()) b.points.push_back(p);
    if (b.points.empty()) continue;
    b.model = cubeModel(b.points, m.voxel);
    b.bounds = boundsOf(b.points, m.voxel / 2);
    for (const auto& p : b.points) owned.insert(keyOf(p, m.voxel));
  }
  if (scene.cloud) {
    for (const auto& p : scene.cloud->points()) {
      if (!region.contains(p)) continue;
      if (scene.tablePlane) {
        const double h = scene.tablePlane->head<3>().dot(p) + (*scene.tablePlane)[3];
        if (h < tableBand) continue;  // the table's own points, and what lies under it
      }
      bool mine = false;
      const VoxelKey k = keyOf(p, m.voxel);
      for (std::int64_t dx = -1; dx <= 1 && !mine; ++dx)
        for (std::int64_t dy = -1; dy <= 1 && !mine; ++dy)
          for (std::int64_t dz = -1; dz <= 1 && !mine; ++dz)
            mine = owned.count({k.x + dx, k.y + dy, k.z + dz}) > 0;
      if (!mine) m.clutter.points.push_back(p);
    }
  }
  m.clutter.tag = kBodyClutter;
  if (!m.clutter.points.empty()) {
    m.clutter.model = cubeModel(m.clutter.points, m.voxel);
    m.clutter.bounds = boundsOf(m.clutter.points, m.voxel / 2);
  }
  return w;
}

struct CollisionCache {
  std::mutex mutex;
  std::shared_ptr<const CollisionWorld> world;
  std::vector<double> key;
};

std::shared_ptr<CollisionCache> makeCollisionCache() { return std::make_shared<CollisionCache>(); }

std::shared_ptr<const CollisionWorld> collisionWorldFor(const Scene& scene, const Box& region,
                                                        double voxel, double tableBand) {
  if (!scene.collisionCache) return CollisionWorld::build(scene, region, voxel, tableBand);
  // What the geometry depends on: the parameters, the cloud and the objects' points.
  std::vector<double> key = {voxel, tableBand, region.min.x(), region.min.y(), region.min.z(),
                             region.max.x(), region.max.y(), region.max.z(),
                             static_cast<double>(reinterpret_cast<std::uintptr_t>(scene.cloud.get())),
                             static_cast<double>(scene.objects.size())};
  for (const auto& o : scene.objects) {
    key.push_back(static_cast<double>(o.points.size()));
    if (!o.points.empty()) key.push_back(o.points.front().sum() + o.points.back().sum());
  }
  std::lock_guard<std::mutex> lock(scene.collisionCache->mutex);
  if (!scene.collisionCache->world || scene.collisionCache->key != key) {
    scene.collisionCache->world = CollisionWorld::build(scene, region, voxel, tableBand);
    scene.collisionCache->key = std::move(key);
  }
  return scene.collisionCache->world;
}

bool CollisionWorld::hasObject(int object) const {
  return object >= 0 && static_cast<std::size_t>(object) < impl_->objects.size() &&
         impl_->objects[static_cast<std::size_t>(object)].model != nullptr;
}

const std::vector<Eigen::Vector3d>& CollisionWorld::clutter() const { return impl_->clutter.points; }
double CollisionWorld::voxel() const { return impl_->voxel; }

Proximity CollisionWorld::nearest(const HandState& hand,
                                  const std::vector<Eigen::Isometry3d>& motions,
                                  const AllowedContacts& allowed, double cap) const {
  const Impl& m = *impl_;
  Proximity best;
  best.distance = cap;
  const auto motionOf = [&](int k) {
    return static_cast<std::size_t>(k) < motions.size() ? motions[static_cast<std::size_t>(k)]
                                                        : Eigen::Isometry3d::Identity();
  };
  // Every obstacle body with its pose now, the held object excepted (it moves with the hand).
  struct Placed {
    const Impl::Body* body;
    Eigen::Isometry3d pose;
    Eigen::AlignedBox3d bounds;
  };
  std::vector<Placed> obstacles;
  obstacles.reserve(m.objects.size() + 1);
  for (const Impl::Body& b : m.objects) {
    if (!b.model || b.tag == hand.held) continue;
    const Eigen::Isometry3d pose = motionOf(b.tag);
    obstacles.push_back({&b, pose, transformed(b.bounds, pose)});
  }
  if (m.clutter.model)
    obstacles.push_back({&m.clutter, Eigen::Isometry3d::Identity(), m.clutter.bounds});

  fcl::DistanceRequestd request(true);
  request.abs_err = 1e-4;
  const auto measure = [&](HandPart part, const fcl::CollisionObjectd& mover,
                           const Eigen::AlignedBox3d& moverBounds) {
    for (const Placed& o : obstacles) {
      if (allowed.allows(part, o.body->tag)) continue;
      if (gap(moverBounds, o.bounds) >= best.distance) continue;
      fcl::CollisionObjectd obstacle(o.body->model, o.pose);
      fcl::DistanceResultd result;
      fcl::distance(&mover, &obstacle, request, result);
      const double d = std::max(result.min_distance, -1.0);
      if (d < best.distance) {
        best.distance = std::max(d, 0.0);
        best.part = part;
        best.body = o.body->tag;
        best.point = result.nearest_points[1];
        if (d <= 0) {
          // In contact the distance query gives no points: where the two touch, from a
          // collision query, or the middle of the overlap of their bounds.
          fcl::CollisionRequestd contactRequest(1, true);
          fcl::CollisionResultd contact;
          fcl::collide(&mover, &obstacle, contactRequest, contact);
          if (contact.numContacts() > 0) best.point = contact.getContact(0).pos;
          else best.point = moverBounds.intersection(o.bounds).center();
        }
      }
    }
  };
  const auto heightOf = [&](const Eigen::Vector3d& p) {
    return m.plane->head<3>().dot(p) + (*m.plane)[3];
  };

  // The palm and the fingers.
  std::array<std::pair<HandPart, gripper::ToolBox>, 3> parts = {
      {{HandPart::Palm, gripper::palm()},
       {HandPart::LeftFinger, gripper::fingers(hand.opening)[0]},
       {HandPart::RightFinger, gripper::fingers(hand.opening)[1]}}};
  for (const auto& [part, box] : parts) {
    Eigen::Isometry3d pose = hand.tool;
    pose.translate(box.centre);
    auto shape = std::make_shared<fcl::Boxd>(2 * box.half);
    const fcl::CollisionObjectd mover(shape, pose);
    Eigen::AlignedBox3d bounds;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? box.half.x() : -box.half.x(),
                                   (c & 2) ? box.half.y() : -box.half.y(),
                                   (c & 4) ? box.half.z() : -box.half.z());
      bounds.extend(pose * corner);
    }
    measure(part, mover, bounds);
    if (m.plane && !allowed.allows(part, kBodyTable)) {
      double lowest = std::numeric_limits<double>::infinity();
      Eigen::Vector3d at = Eigen::Vector3d::Zero();
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner =
            pose * Eigen::Vector3d((c & 1) ? box.half.x() : -box.half.x(),
                                   (c & 2) ? box.half.y() : -box.half.y(),
                                   (c & 4) ? box.half.z() : -box.half.z());
        const double h = heightOf(corner);
        if (h < lowest) lowest = h, at = corner;
      }
      if (lowest < best.distance) {
        best.distance = std::max(lowest, 0.0);
        best.part = part;
        best.body = kBodyTable;
        best.point = at - lowest * m.plane->head<3>();
      }
    }
  }

  // The held object, where the hand has carried it.
  if (hand.held >= 0 && hasObject(hand.held)) {
    const Impl::Body& b = m.objects[static_cast<std::size_t>(hand.held)];
    const Eigen::Isometry3d pose = motionOf(hand.held);
    const fcl::CollisionObjectd mover(b.model, pose);
    measure(HandPart::Held, mover, transformed(b.bounds, pose));
    if (m.plane && !allowed.allows(HandPart::Held, kBodyTable)) {
      for (const auto& p : b.points) {
        const Eigen::Vector3d q = pose * p;
        const double h = heightOf(q) - m.voxel / 2;
        if (h < best.distance) {
          best.distance = std::max(h, 0.0);
          best.part = HandPart::Held;
          best.body = kBodyTable;
          best.point = q - heightOf(q) * m.plane->head<3>();
        }
      }
    }
  }
  if (best.body == kBodyNone) best.distance = std::numeric_limits<double>::infinity();
  return best;
}

}  // namespace gw::plan

#include "plan/physical.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace gw::plan {

namespace {

constexpr double kContactBand = 0.01;    // m above the lowest gap: still touching
constexpr double kCentreMargin = 0.03;   // m: the centre of seen points may lie this far off
constexpr double kHookBand = 0.03;       // m below a support's highest point: its top (a hook)
constexpr double kHangBelow = 0.02;      // m: a hung object's centre lies this far below the contact
// A hung object's parts between these depths below the top of its contact with the hook, at least kStraddleGap
// beyond the hook's sides, show that the hook passes through it.
constexpr double kStraddleTop = 0.01, kStraddleBottom = 0.04, kStraddleGap = 0.02;
constexpr double kUnseenBottom = 0.03;   // m: a seen object this close to the table stands on it
// An object that lands on one point with its centre beside it tips about that point until a second
// part meets the same support: a part up to this slope (15 degrees) higher over its horizontal
// distance from the first contact comes down and carries it too (a headphone lands on one ear cup
// and settles on both). A part that would come down on another body (the table beside a hand)
// does not: the object then rests on neither.
constexpr double kSettleSlope = 0.268;

std::vector<Eigen::Vector3d> movedPoints(const Scene& scene, const WorldState& world, int k) {
  std::vector<Eigen::Vector3d> out;
  const auto& pts = scene.objects[static_cast<std::size_t>(k)].points;
  const Eigen::Isometry3d& m = world.objects[static_cast<std::size_t>(k)].motion;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(m * p);
  return out;
}

// 2D convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Distance from p to the convex polygon (0 inside).
double polygonDistance(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& h) {
  if (h.empty()) return std::numeric_limits<double>::infinity();
  if (h.size() == 1) return (p - h[0]).norm();
  bool inside = h.size() >= 3;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    d = std::min(d, segmentDistance(p, a, b));
    if ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() < 0) inside = false;
  }
  return inside ? 0.0 : d;
}

struct CellKey {
  std::int64_t x, y;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return static_cast<std::size_t>(k.x * 73856093) ^ static_cast<std::size_t>(k.y * 19349663);
  }
};

struct Top {
  Eigen::Vector3d p;
  int body;
};

}  // namespace

GraspContact graspContact(const Scene& scene, const WorldState& world, const CollisionWorld& cw,
                          const Eigen::Isometry3d& tool, int named) {
  GraspContact g;
  g.namedDistance = std::numeric_limits<double>::infinity();
  const gripper::ToolBox box = gripper::closingVolume();
  const Eigen::Vector3d half = box.half.array() + cw.voxel() / 2;
  const Eigen::Isometry3d inv = tool.inverse();
  double bestOpening = 0;
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    if (static_cast<int>(k) == world.held) continue;
    const Eigen::Isometry3d m = inv * world.objects[k].motion;
    int count = 0;
    double maxY = 0;
    for (const auto& p : scene.objects[k].points) {
      const Eigen::Vector3d q = m * p;
      const Eigen::Vector3d rel = q - box.centre;
      if (static_cast<int>(k) == named) g.namedDistance = std::min(g.namedDistance, rel.norm());
      if ((rel.cwiseAbs().array() <= half.array()).all()) {
        ++count;
        maxY = std::max(maxY, std::fabs(q.y()));
      }
    }
    if (static_cast<int>(k) == named) g.namedPoints = count;
    if (count > g.points) {
      g.points = count;
      g.object = static_cast<int>(k);
      bestOpening = maxY;
    }
  }
  if (named >= 0 && g.namedPoints > 0 && g.object != named) {
    // The named object is between the pads too: the fingers close on it and what is beside it.
    g.object = named;
  }
  g.opening = std::clamp(2 * (bestOpening + cw.voxel() / 2), 0.0, gripper::kMaxOpening);
  return g;
}

Rest restOf(int object, const Scene& scene, const WorldState& world, const CollisionWorld& cw) {
  Rest r;
  if (object < 0 || scene.objects[static_cast<std::size_t>(object)].points.empty()) return r;
  r.known = true;
  const double v = cw.voxel();
  const std::vector<Eigen::Vector3d> held = movedPoints(scene, world, object);

  // Everything else, by column of the voxel grid.
  std::unordered_map<CellKey, std::vector<Top>, CellHash> columns;
  const auto cellOf = [&](const Eigen::Vector3d& p) {
    return CellKey{static_cast<std::int64_t>(std::floor(p.x() / v)),
                   static_cast<std::int64_t>(std::floor(p.y() / v))};
  };
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    if (static_cast<int>(k) == object) continue;
    for (const auto& p : movedPoints(scene, world, static_cast<int>(k)))
      columns[cellOf(p)].push_back({p, static_cast<int>(k)});
  }
  for (const auto& p : cw.clutter()) columns[cellOf(p)].push_back({p, kBodyClutter});

  // How far each point would fall before its cube meets a cube below it or the table.
  std::vector<double> drop(held.size(), std::numeric_limits<double>::infinity());
  std::vector<int> body(held.size(), kBodyNone);
  for (std::size_t i = 0; i < held.size(); ++i) {
    const Eigen::Vector3d& q = held[i];
    if (scene.tablePlane) {
      drop[i] = scene.tablePlane->head<3>().dot(q) + (*scene.tablePlane)[3] - v / 2;
      body[i] = kBodyTable;
    }
    const CellKey c = cellOf(q);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = columns.find({c.x + dx, c.y + dy});
        if (it == columns.end()) continue;
        for (const Top& t : it->second) {
          if (std::fabs(t.p.x() - q.x()) >= v || std::fabs(t.p.y() - q.y()) >= v) continue;
          if (t.p.z() > q.z() + v / 2) continue;  // above this point: not under it
          const double d = q.z() - t.p.z() - v;
          if (d < drop[i]) drop[i] = d, body[i] = t.body;
        }
      }
  }
  // The bottom a camera cannot see: an object the scene saw standing on the table (its lowest
  // point within a few centimetres of it) reaches down to the table there, so its lowest ring of
  // points is that much lower than seen.
  if (scene.tablePlane) {
    double low = std::numeric_limits<double>::infinity(), seenLow = low;
    for (const auto& p : scene.objects[static_cast<std::size_t>(object)].points)
      low = std::min(low, scene.tablePlane->head<3>().dot(p) + (*scene.tablePlane)[3]);
    for (const auto& q : held) seenLow = std::min(seenLow, q.z());
    const double sink = low - v / 2;
    if (sink > 0 && sink < kUnseenBottom)
      for (std::size_t i = 0; i < held.size(); ++i)
        if (held[i].z() <= seenLow + kUnseenBottom) drop[i] -= sink;
  }
  const auto lowest = std::min_element(drop.begin(), drop.end());
  if (lowest == drop.end() || !std::isfinite(*lowest)) return r;  // nothing under it at all
  const double minDrop = *lowest;
  r.body = body[static_cast<std::size_t>(lowest - drop.begin())];
  r.drop = std::max(0.0, minDrop);

  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& q : held) centre += q;
  centre /= static_cast<double>(held.size());
  std::vector<Eigen::Vector2d> contacts;
  Eigen::Vector3d contactSum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < held.size(); ++i)
    if (drop[i] <= minDrop + kContactBand) {
      contacts.push_back(held[i].head<2>());
      contactSum += held[i];
    }
  r.contact = contactSum / static_cast<double>(contacts.size());
  const Eigen::Vector2d first = held[static_cast<std::size_t>(lowest - drop.begin())].head<2>();
  std::vector<Eigen::Vector2d> settled;
  for (std::size_t i = 0; i < held.size(); ++i)
    if (body[i] == r.body && drop[i] <= minDrop + kContactBand + kSettleSlope * (held[i].head<2>() - first).norm())
      settled.push_back(held[i].head<2>());

  // Hanging: the contact at the top of an object (its hook), the centre below it. A hung object
  // swings about the hook until its centre is under it; it falls off only past the hook's ends,
  // so the centre is measured along the hook's length only.
  if (r.body >= 0) {
    const std::vector<Eigen::Vector3d> support = movedPoints(scene, world, r.body);
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& p : support) top = std::max(top, p.z());
    if (r.contact.z() >= top - kHookBand && centre.z() < r.contact.z() - kHangBelow) {
      std::vector<Eigen::Vector2d> hook;
      for (const auto& p : support)
        if (p.z() >= top - kHookBand) hook.push_back(p.head<2>());
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto& p : hook) mean += p;
      mean /= static_cast<double>(hook.size());
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (const auto& p : hook) cov += (p - mean) * (p - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const Eigen::Vector2d axis = eig.eigenvectors().col(1);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const auto& p : hook) {
        const double s = (p - mean).dot(axis);
        lo = std::min(lo, s), hi = std::max(hi, s);
      }
      const double along = (centre.head<2>() - mean).dot(axis);
      // The hook passes through the object's opening: just below the contact the object comes down
      // beside the hook, clear of it. A band laid along the bar has nothing beside the bar
      // there: it rolls along the bar like a wheel and off its end.
      const Eigen::Vector2d across(-axis.y(), axis.x());
      double hookHalfWidth = 0;
      for (const auto& p : hook) hookHalfWidth = std::max(hookHalfWidth, std::fabs((p - mean).dot(across)));
      double contactTop = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < held.size(); ++i)
        if (drop[i] <= minDrop + kContactBand) contactTop = std::max(contactTop, held[i].z());
      bool front = false, back = false;
      for (const auto& q : held) {
        const double below = contactTop - q.z();
        if (below < kStraddleTop || below > kStraddleBottom) continue;
        const double side = (q.head<2>() - mean).dot(across);
        front = front || side > hookHalfWidth + kStraddleGap;
        back = back || side < -hookHalfWidth - kStraddleGap;
      }
      r.hung = true;
      // One side is enough: the camera often sees the band come down on its own side of the
      // hook only, the far side hidden behind the hook and the post.
      r.throughHook = front || back;
      r.centred = along >= lo - kCentreMargin && along <= hi + kCentreMargin && r.throughHook;
    }
  }
  if (!r.hung) r.centred = polygonDistance(centre.head<2>(), hull(settled)) <= kCentreMargin;
  r.supported = minDrop <= kRestReach && r.centred;
  return r;
}

}  // namespace gw::plan

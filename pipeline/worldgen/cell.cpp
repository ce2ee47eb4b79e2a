#include "worldgen/cell.h"

#include "core/numbers.h"
#include "worldgen/random.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace gw::worldgen {

namespace {

// Headphone (object frame: origin where it stands on the table, ear cups along y, z up).
constexpr double kCupRadius = 0.045, kCupWidth = 0.03, kCupOffset = 0.075;
constexpr double kBandCentreZ = 0.07, kBandRadius = 0.08, kBandTube = 0.011;
const Eigen::Vector3d kBridge(0, 0, kBandCentreZ + kBandRadius);  // centre of the band's top
// Stand (object frame: origin at the bottom centre of its base; the hook is a bar along x).
constexpr double kBaseSize = 0.14, kBaseHeight = 0.015, kPostRadius = 0.012, kPostHeight = 0.30;
constexpr double kHookRadius = 0.012, kHookHalfLength = 0.05;
const Eigen::Vector3d kHookCentre(0, 0, kBaseHeight + kPostHeight);
const Eigen::Vector3d kHookTop(0, 0, kBaseHeight + kPostHeight + kHookRadius);
// The user's hand (Task 4): a palm-sized pad.
const Eigen::Vector3d kHandSize(0.09, 0.18, 0.03);

const Eigen::Vector3d kBandColour(0.16, 0.16, 0.19), kCupColour(0.07, 0.07, 0.09);
const Eigen::Vector3d kStandColour(0.75, 0.75, 0.78), kBaseColour(0.32, 0.28, 0.26);
const Eigen::Vector3d kSkinColour(0.90, 0.68, 0.55), kTableColour(0.62, 0.45, 0.28);

// The region the arm reaches comfortably with a top-down grasp, inside the safe zone [0, 1]^3.
constexpr double kKeyMinX = 0.32, kKeyMaxX = 0.58, kKeyMinY = 0.06, kKeyMaxY = 0.42;
// The key places lie within this distance of the robot's base axis: carried over the stand (the
// tool 0.51 m high, pointing down), a Panda's wrist reaches no farther out than about 0.62 m.
constexpr double kKeyMaxRadius = 0.62;

Eigen::Isometry3d poseAt(double x, double y, double yaw, double z = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  return t;
}

std::vector<Shape> headphoneShapes() {
  std::vector<Shape> s;
  for (double side : {-1.0, 1.0}) {
    Eigen::Isometry3d cup = translation(0, side * kCupOffset, kCupRadius);
    cup.rotate(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
    s.push_back(Shape::cylinder(cup, kCupRadius, kCupWidth, kCupColour));
  }
  constexpr int kSegments = 10;
  auto arc = [](int i) {
    const double a = kPi * i / kSegments;
    return Eigen::Vector3d(0, kBandRadius * std::cos(a), kBandCentreZ + kBandRadius * std::sin(a));
  };
  for (int i = 0; i < kSegments; ++i) s.push_back(Shape::capsule(arc(i), arc(i + 1), kBandTube, kBandColour));
  return s;
}

std::vector<Shape> standShapes() {
  return {Shape::box(translation(0, 0, kBaseHeight / 2), {kBaseSize, kBaseSize, kBaseHeight}, kBaseColour),
          Shape::cylinder(translation(0, 0, kBaseHeight + kPostHeight / 2), kPostRadius, kPostHeight, kStandColour),
          Shape::capsule(kHookCentre - Eigen::Vector3d(kHookHalfLength, 0, 0),
                         kHookCentre + Eigen::Vector3d(kHookHalfLength, 0, 0), kHookRadius, kStandColour)};
}

struct Distractor {
  const char* name;
  bool fragile;
  std::vector<Shape> shapes;
};

std::vector<Distractor> distractorKinds() {
  return {
      {"mug", true,
       {Shape::cylinder(translation(0, 0, 0.05), 0.04, 0.10, {0.86, 0.86, 0.80}),
        Shape::capsule({0.052, 0, 0.025}, {0.052, 0, 0.075}, 0.009, {0.86, 0.86, 0.80})}},
      {"box", false, {Shape::box(translation(0, 0, 0.035), {0.08, 0.06, 0.07}, {0.18, 0.36, 0.78})}},
      {"bottle", false,
       {Shape::cylinder(translation(0, 0, 0.065), 0.035, 0.13, {0.20, 0.58, 0.30}),
        Shape::capsule({0, 0, 0.13}, {0, 0, 0.17}, 0.015, {0.20, 0.58, 0.30})}},
      {"can", false, {Shape::cylinder(translation(0, 0, 0.06), 0.033, 0.12, {0.80, 0.10, 0.10})}},
  };
}

CellObject makeObject(const std::string& name, int label, bool fragile, const Eigen::Isometry3d& pose,
                      const std::vector<Shape>& local) {
  CellObject o;
  o.name = name;
  o.label = label;
  o.fragile = fragile;
  o.pose = pose;
  for (const auto& s : local) o.shapes.push_back(s.transformed(pose));
  return o;
}

double segmentDistance2D(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Whether one of `shapes` lies on the camera's line of sight to `p`, more than 2 cm before it.
bool hiddenFromCamera(const Camera& camera, const Eigen::Vector3d& p, const std::vector<Shape>& shapes) {
  const Eigen::Vector3d eye = camera.cameraToBase.translation();
  const double distance = (p - eye).norm();
  const Eigen::Vector3d dir = (p - eye) / distance;
  for (const auto& s : shapes)
    if (auto hit = intersect(s, eye, dir); hit && hit->t < distance - 0.02) return true;
  return false;
}

// Key positions (headphone, stand, destination, hand) at least `gap` apart in the key region.
std::vector<Eigen::Vector2d> sampleKeyPoints(SeededRandom& rng, int count) {
  std::vector<Eigen::Vector2d> points;
  for (int attempt = 0; attempt < 4000; ++attempt) {
    const double gap = attempt < 2000 ? 0.24 : 0.20;
    points.clear();
    for (int i = 0; i < count; ++i) points.emplace_back(rng.uniform(kKeyMinX, kKeyMaxX), rng.uniform(kKeyMinY, kKeyMaxY));
    bool ok = true;
    for (int i = 0; i < count && ok; ++i) ok = points[i].norm() <= kKeyMaxRadius;
    for (int i = 0; i < count && ok; ++i)
      for (int k = i + 1; k < count && ok; ++k) ok = (points[i] - points[k]).norm() >= gap;
    if (ok) return points;
  }
  return points;  // the last draw; unreachable in practice for up to four points in this region
}

std::string number2(double v) { return formatFixed(std::fabs(v) < 0.005 ? 0.0 : v, 2); }
std::string number3(double v) { return formatFixed(std::fabs(v) < 0.0005 ? 0.0 : v, 3); }
std::string pointText(const Eigen::Vector3d& p, bool centimetres = false) {
  auto n = centimetres ? number2 : number3;
  return "[" + n(p.x()) + ", " + n(p.y()) + ", " + n(p.z()) + "]";
}

double round2(double v) { return std::round(v * 100) / 100; }

nlohmann::json pointJson(const Eigen::Vector3d& p) {
  return nlohmann::json::array({std::round(p.x() * 1e4) / 1e4, std::round(p.y() * 1e4) / 1e4, std::round(p.z() * 1e4) / 1e4});
}

class ReferencePlan {
 public:
  explicit ReferencePlan(WorkCell& cell) : cell_(cell) {}
  void pick(const std::string& name, const Eigen::Vector3d& grip) {
    place(name, grip);
    travel(above(grip));
    move(grip);
    step("grasp('" + name + "')");
    move(above(grip));
    held_ = cell_.find(name);
    heldGrip_ = grip;
  }
  // The approach to the release carries the held object's lowest point kCarryClearance over
  // every other object near the way from the grasp to the release, so that nothing it carries
  // sweeps through what stands there (the headphone hangs 16 cm below its bridge, the stand 32 cm
  // below its hook).
  void putDown(const std::string& placeName, const Eigen::Vector3d& at) {
    Eigen::Vector3d approach = above(at);
    if (held_ >= 0) {
      double depth = 0, reach = 0;
      for (const auto& s : cell_.objects[static_cast<std::size_t>(held_)].shapes) {
        depth = std::max(depth, heldGrip_.z() - s.minZ());
        reach = std::max(reach, (s.boundCentre() - heldGrip_).head<2>().norm() + xyRadius(s));
      }
      double tallest = 0;
      for (std::size_t i = 0; i < cell_.objects.size(); ++i) {
        if (static_cast<int>(i) == held_) continue;
        const Eigen::Vector3d shift = shifts_.count(static_cast<int>(i)) ? shifts_.at(static_cast<int>(i)) : Eigen::Vector3d::Zero();
        for (const auto& s : cell_.objects[i].shapes) {
          const Eigen::Vector2d c = (s.boundCentre() + shift).head<2>();
          if (segmentDistance2D(c, heldGrip_.head<2>(), at.head<2>()) < reach + xyRadius(s) + kCarryClearance)
            tallest = std::max(tallest, s.maxZ() + shift.z());
        }
      }
      approach.z() = std::min(1.0, std::max(approach.z(), tallest + depth + kCarryClearance));
      shifts_[held_] = at - heldGrip_;
    }
    place(placeName, at, approach);
    travel(approach);
    move(at);
    step("release()");
    move(above(at));
    held_ = -1;
  }
  // Turns the held object about the vertical so that its x axis lies along `yaw` (mod 180
  // degrees): a headphone's band then crosses the stand's hook bar square and hangs on it. The
  // tool's z points down, so rotate(a) turns what it holds by -a about the base's z.
  void alignYaw(const Eigen::Isometry3d& heldPose, double yaw) {
    const Eigen::Vector3d x = heldPose.linear().col(0);
    double delta = yaw - std::atan2(x.y(), x.x());
    while (delta > kPi / 2) delta -= kPi;
    while (delta <= -kPi / 2) delta += kPi;
    if (std::fabs(delta) < 1e-3) return;
    step("rotate(" + formatFixed(-delta * 180 / kPi, 1) + ")");
  }
  nlohmann::json json() const {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : cell_.objects) objects.push_back({{"name", o.name}, {"position", pointJson(o.graspPoints.front())}});
    return {{"scene_description", {{"objects", objects}}}, {"task_steps", steps_}, {"issues", nlohmann::json::array()},
            {"flag", 1}};
  }

 private:
  static Eigen::Vector3d above(const Eigen::Vector3d& p) {
    return {p.x(), p.y(), std::min(1.0, p.z() + kApproachHeight)};
  }
  void place(const std::string& name, const Eigen::Vector3d& p) { place(name, p, above(p)); }
  void place(const std::string& name, const Eigen::Vector3d& p, const Eigen::Vector3d& approach) {
    for (std::size_t i = 0; i + 1 < cell_.places.size(); ++i)
      if (cell_.places[i].name == name) {
        cell_.places[i].point = p;
        cell_.places[i + 1].point = approach;
        return;
      }
    cell_.places.push_back({name, p});
    cell_.places.push_back({"above " + name, approach});
  }
  void step(const std::string& action) {
    steps_.push_back({{"step_id", static_cast<int>(steps_.size()) + 1}, {"action", action}});
  }
  void move(const Eigen::Vector3d& p) {
    step("move_to(" + pointText(p) + ")");
    last_ = p;
  }
  // Rise first where the next point lies more than 5 cm higher, go over level first where it lies
  // more than 5 cm lower: no path climbs or dives past the stand's hook.
  void travel(const Eigen::Vector3d& p) {
    if (last_ && p.z() > last_->z() + 0.05) move({last_->x(), last_->y(), p.z()});
    if (last_ && p.z() < last_->z() - 0.05) move({p.x(), p.y(), last_->z()});
    move(p);
  }

  WorkCell& cell_;
  nlohmann::json steps_ = nlohmann::json::array();
  std::optional<Eigen::Vector3d> last_;
  // How far a shape reaches from its bound centre in the horizontal.
  static double xyRadius(const Shape& s) {
    switch (s.kind) {
      case ShapeKind::Box: {
        const Eigen::Matrix3d r = s.pose.linear();
        return (r.topRows<2>().cwiseAbs() * s.half).norm();
      }
      case ShapeKind::Cylinder: return s.halfLength * s.pose.linear().col(2).head<2>().norm() + s.radius;
      case ShapeKind::Capsule: return (s.b - s.a).head<2>().norm() / 2 + s.radius;
    }
    return s.boundRadius();
  }
  std::map<int, Eigen::Vector3d> shifts_;  // where the plan has moved an object to, by index
  int held_ = -1;  // the object carried, -1 when the gripper is empty
  Eigen::Vector3d heldGrip_ = Eigen::Vector3d::Zero();
};

std::string fill(std::string text, const Eigen::Vector3d& p) {
  const auto at = text.find("[x, y, z]");
  if (at != std::string::npos) text.replace(at, 9, pointText(p, true));
  return text;
}

Camera defaultCamera() {
  Camera c;
  const Eigen::Vector3d eye(1.30, 0.20, 0.80), target(0.45, 0.24, 0.10);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  c.cameraToBase.linear().col(0) = x;
  c.cameraToBase.linear().col(1) = y;
  c.cameraToBase.linear().col(2) = z;
  c.cameraToBase.translation() = eye;
  return c;
}

}  // namespace

int WorkCell::find(const std::string& name) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> taskPhrasings(int task) {
  switch (task) {
    case 1:
      return {"hang the headphone on the stand", "hang the headphones on the hook of the stand",
              "put the headphones on the headphone stand", "place the headphone onto the stand's hook"};
    case 2:
      return {"take the headphone off the stand and place it at [x, y, z]",
              "remove the headphones from the stand, then put them at [x, y, z]",
              "lift the headphone off the stand and set it down at [x, y, z]"};
    case 3:
      return {"move the stand to [x, y, z], then hang the headphone on it",
              "put the stand at [x, y, z] and hang the headphones on the stand",
              "place the stand at [x, y, z]; then hang the headphones on it"};
    case 4:
      return {"I want to listen to music", "I'd like to listen to some music", "hand me the headphones",
              "please give me the headphone"};
    default: return {};
  }
}

WorkCell makeWorkCell(int task, std::uint64_t seed) {
  WorkCell cell;
  cell.task = task;
  cell.seed = seed;
  cell.camera = defaultCamera();
  SeededRandom rng(seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(task) * 0xD1B54A32D192ED03ull + 1);
  const auto phrasings = taskPhrasings(task);
  cell.phrasing = rng.integer(0, static_cast<int>(phrasings.size()) - 1);
  cell.table.push_back(Shape::box(translation(0.70, 0.20, -0.02), {1.4, 1.6, 0.04}, kTableColour));
  // The room around it: a floor 0.75 m below the table top, walls and a ceiling, so that every
  // ray of a spinning LiDAR meets something, as in a real work cell.
  const Eigen::Vector3d floorColour(0.42, 0.42, 0.40), wallColour(0.78, 0.77, 0.74);
  cell.table.push_back(Shape::box(translation(0.6, 0.2, -0.80), {8.0, 8.0, 0.10}, floorColour));
  cell.table.push_back(Shape::box(translation(0.6, 0.2, 2.45), {8.0, 8.0, 0.10}, wallColour));
  cell.table.push_back(Shape::box(translation(-1.6, 0.2, 0.8), {0.10, 8.0, 3.3}, wallColour));
  cell.table.push_back(Shape::box(translation(3.4, 0.2, 0.8), {0.10, 8.0, 3.3}, wallColour));
  cell.table.push_back(Shape::box(translation(0.6, -2.8, 0.8), {8.0, 0.10, 3.3}, wallColour));
  cell.table.push_back(Shape::box(translation(0.6, 3.2, 0.8), {8.0, 0.10, 3.3}, wallColour));

  // Key places: stand, headphone (on the table for Tasks 1, 3, 4), the destination or the hand.
  const int keys = task <= 2 ? 2 : 3;
  // A headphone on the table is drawn again where the stand hides its band's top (the grasp
  // point) from the camera: the reference plan grasps what the camera sees, as an operator's would.
  std::vector<Eigen::Vector2d> key;
  double standYaw = 0;
  Eigen::Isometry3d standPose, headphonePose;
  for (int attempt = 0; attempt < 100; ++attempt) {
    key = sampleKeyPoints(rng, keys);
    standYaw = rng.uniform(-kPi / 2, kPi / 2);
    standPose = poseAt(key[0].x(), key[0].y(), standYaw);
    if (task == 2) {
      // Hanging: the band's underside on the hook bar, the ear cups either side of the post.
      headphonePose = standPose * translation(0, 0, kHookTop.z() + kBandTube - kBridge.z());
      break;
    }
    headphonePose = poseAt(key[1].x(), key[1].y(), rng.uniform(-kPi, kPi));
    std::vector<Shape> stand;
    for (const auto& sh : standShapes()) stand.push_back(sh.transformed(standPose));
    if (!hiddenFromCamera(cell.camera, headphonePose * kBridge, stand)) break;
  }
  cell.objects.push_back(makeObject("headphone", 1, false, headphonePose, headphoneShapes()));
  cell.objects.back().graspPoints.push_back(headphonePose * kBridge);
  cell.objects.push_back(makeObject("stand", 2, false, standPose, standShapes()));
  cell.objects.back().graspPoints.push_back(standPose * kHookCentre);
  cell.hook = standPose * kHookTop;
  const Eigen::Vector2d last = key.back();
  if (task == 4) {
    const Eigen::Isometry3d handPose = poseAt(last.x(), last.y(), rng.uniform(-0.3, 0.3));
    cell.objects.push_back(makeObject("hand", 3, false, handPose,
                                      {Shape::box(translation(0, 0, kHandSize.z() / 2), kHandSize, kSkinColour)}));
    cell.hand = handPose * Eigen::Vector3d(0, 0, kHandSize.z());
    cell.objects.back().graspPoints.push_back(*cell.hand);
  }
  if (task == 2) cell.destination = Eigen::Vector3d(round2(last.x()), round2(last.y()), 0.16);
  if (task == 3) cell.destination = Eigen::Vector3d(round2(last.x()), round2(last.y()), 0.0);

  // Distractors: away from the key places and from the straight paths between them.
  std::vector<Eigen::Vector2d> keyXY(key.begin(), key.end());
  if (task == 2) keyXY.push_back(key[0]);
  auto kinds = distractorKinds();
  const int count = rng.integer(0, 4);
  for (std::size_t i = kinds.size(); i > 1; --i) std::swap(kinds[i - 1], kinds[static_cast<std::size_t>(rng.integer(0, static_cast<int>(i) - 1))]);
  std::vector<Eigen::Vector2d> placed;
  for (int d = 0; d < count; ++d) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const Eigen::Vector2d p(rng.uniform(0.22, 0.80), rng.uniform(-0.14, 0.62));
      bool ok = true;
      for (const auto& k : keyXY) ok = ok && (p - k).norm() >= 0.20;
      for (const auto& q : placed) ok = ok && (p - q).norm() >= 0.13;
      for (std::size_t a = 0; a < keyXY.size() && ok; ++a)
        for (std::size_t b = a + 1; b < keyXY.size() && ok; ++b) ok = segmentDistance2D(p, keyXY[a], keyXY[b]) >= 0.17;
      if (!ok) continue;
      const Distractor& kind = kinds[static_cast<std::size_t>(d)];
      const Eigen::Isometry3d pose = poseAt(p.x(), p.y(), rng.uniform(-kPi, kPi));
      // Nor does a distractor hide a grasp point of the task's objects.
      std::vector<Shape> shapes;
      for (const auto& sh : kind.shapes) shapes.push_back(sh.transformed(pose));
      for (int k = 0; k < 2 && ok; ++k)
        ok = !hiddenFromCamera(cell.camera, cell.objects[static_cast<std::size_t>(k)].graspPoints.front(), shapes);
      if (!ok) continue;
      placed.push_back(p);
      cell.objects.push_back(makeObject(kind.name, static_cast<int>(cell.objects.size()) + 1, kind.fragile, pose, kind.shapes));
      cell.objects.back().graspPoints.push_back(pose.translation() + Eigen::Vector3d(0, 0, kind.shapes.front().maxZ() / 2));
      break;
    }
  }

  // Task text, goal and reference plan.
  const Eigen::Vector3d bridge = cell.objects[0].graspPoints.front();
  const Eigen::Vector3d release = Eigen::Vector3d(0, 0, kPlaceClearance);
  ReferencePlan plan(cell);
  using nlohmann::json;
  switch (task) {
    case 1:
      plan.pick("headphone", bridge);
      plan.alignYaw(headphonePose, standYaw);
      plan.putDown("hook", cell.hook + release);
      cell.goal = json::array({{{"kind", "hang"}, {"object", "headphone"}, {"support", "stand"}}});
      break;
    case 2:
      plan.pick("headphone", bridge);
      plan.putDown("destination", *cell.destination);
      cell.goal = json::array({{{"kind", "at"}, {"object", "headphone"}, {"point", pointJson(*cell.destination)}}});
      break;
    case 3: {
      const Eigen::Vector3d grip = cell.objects[1].graspPoints.front();
      const Eigen::Vector3d standAt = *cell.destination + Eigen::Vector3d(0, 0, kHookCentre.z()) + release;
      plan.pick("stand", grip);
      plan.putDown("destination", standAt);
      plan.pick("headphone", bridge);
      plan.alignYaw(headphonePose, standYaw);
      plan.putDown("hook", cell.hook + (standAt - grip) + release);
      cell.goal = json::array({{{"kind", "at"}, {"object", "stand"}, {"point", pointJson(*cell.destination)}},
                               {{"kind", "hang"}, {"object", "headphone"}, {"support", "stand"}}});
      break;
    }
    case 4:
      plan.pick("headphone", bridge);
      // Both ear cups on the palm: the headphone's cups along the hand's length.
      plan.alignYaw(headphonePose, std::atan2(cell.objects[2].pose.linear()(1, 0), cell.objects[2].pose.linear()(0, 0)));
      plan.putDown("hand", *cell.hand + Eigen::Vector3d(0, 0, kBridge.z()));  // resting on the palm
      cell.goal = json::array({{{"kind", "on"}, {"object", "headphone"}, {"support", "hand"}}});
      break;
    default: break;
  }
  cell.taskText = phrasings.empty() ? std::string() : fill(phrasings[static_cast<std::size_t>(cell.phrasing)],
                                                            cell.destination.value_or(Eigen::Vector3d::Zero()));
  cell.referencePlan = plan.json();
  return cell;
}

}  // namespace gw::worldgen

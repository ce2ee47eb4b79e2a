#include "physics/truth_simulation.h"

#include "core/numbers.h"
#include "physics/bullet_shapes.h"
#include "plan/gripper.h"
#include "plan/scene.h"
#include "plan/simulation.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

namespace gw::physics {

namespace {

constexpr int kGripper = -2;  // body index of the hand in contacts
constexpr double kMaxFallM = 0.03;  // m an object may sink after its release (it was let go 1 cm up)
constexpr double kFriction = 0.8;
constexpr double kRollingFriction = 0.01;  // m: ear pads and rubber feet squash; they do not roll like wheels

std::string point(const Eigen::Vector3d& p) {
  return "[" + formatFixed(p.x(), 3) + ", " + formatFixed(p.y(), 3) + ", " + formatFixed(p.z(), 3) + "]";
}

struct Body {
  std::string name;
  bool table = false;
  std::vector<worldgen::Shape> shapes0;  // base frame, at the start
  Eigen::Isometry3d frame0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();  // now
  std::unique_ptr<BodyShape> shape;
  std::unique_ptr<btCollisionObject> object;
  std::vector<int> hookChildren;  // capsule children: a stand's hook bar
  std::optional<Eigen::Vector3d> grasp0;  // the generator's grasp point, at the start
  bool atRest = true;
  double speed = 0, spin = 0;  // after the last settle

  Eigen::Isometry3d motion() const { return frame * frame0.inverse(); }
};

struct Hit {
  int other = -1;     // body index
  int otherChild = -1;
  double distance = 0;  // negative: penetration
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct Collector : btCollisionWorld::ContactResultCallback {
  const btCollisionObject* self = nullptr;
  std::vector<Hit> hits;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* w0, int, int index0,
                           const btCollisionObjectWrapper* w1, int, int index1) override {
    const bool selfFirst = w0->getCollisionObject() == self;
    const btCollisionObject* other = selfFirst ? w1->getCollisionObject() : w0->getCollisionObject();
    if (other == self) return 0;
    Hit h;
    h.other = other->getUserIndex();
    h.otherChild = selfFirst ? index1 : index0;
    h.distance = cp.getDistance();
    h.point = fromBullet(selfFirst ? cp.getPositionWorldOnB() : cp.getPositionWorldOnA());
    hits.push_back(h);
    return 0;
  }
};

struct Contact {
  int a = kGripper;  // kGripper or the held body
  int b = -1;
  double depth = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

using Pair = std::pair<int, int>;

class TruthSim {
 public:
  TruthSim(const worldgen::WorkCell& cell, const TruthSettings& s);
  TruthVerdict run(const plan::Plan& plan);

 private:
  const worldgen::WorkCell& cell_;
  const TruthSettings& s_;
  btDefaultCollisionConfiguration config_;
  btCollisionDispatcher dispatcher_{&config_};
  btDbvtBroadphase broadphase_;
  btCollisionWorld world_{&dispatcher_, &broadphase_, &config_};
  std::vector<Body> bodies_;
  std::unique_ptr<BodyShape> handShape_, closingShape_;
  btCollisionObject hand_, closing_;
  std::optional<Eigen::Vector3d> tcp_;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  int held_ = -1;
  Eigen::Isometry3d heldOffset_ = Eigen::Isometry3d::Identity();  // tool -> held body
  std::set<int> graspSupports_;  // what the held object rested on when it was grasped
  int lastGrasped_ = -1, lastReleased_ = -1;
  TruthVerdict v_;

  Eigen::Isometry3d tool() const { return plan::gripper::toolPose(tcp_.value_or(Eigen::Vector3d::Zero()), rotation_); }
  void place(int body, const Eigen::Isometry3d& frame);
  void setTool(const Eigen::Vector3d& tcp, const Eigen::Matrix3d& rotation);
  std::vector<Hit> touching(btCollisionObject& object, double within);
  std::vector<Contact> contactsHere();
  int graspTarget();
  std::set<int> touchedBy(int body);
  bool judge(std::vector<Contact> contacts, const plan::PlanStep& step, std::size_t index, const plan::Plan& plan);
  bool motion(const Eigen::Vector3d& tcp, const Eigen::Matrix3d& rotation, const plan::PlanStep& step,
              std::size_t index, const plan::Plan& plan);
  void grasp(const plan::PlanStep& step);
  void release(const plan::PlanStep& step);
  void settle(int body);
  std::optional<Eigen::Vector3d> objectTarget(const std::string& name) const;
  int bodyNamed(const std::string& name) const;
  std::string nameOf(int body) const { return body == kGripper ? "gripper" : bodies_[static_cast<std::size_t>(body)].name; }
  void goals();
  bool fail(const std::string& why) {
    v_.success = false;
    if (v_.reason.empty()) v_.reason = why;
    v_.events.push_back(why);
    return false;
  }
};

TruthSim::TruthSim(const worldgen::WorkCell& cell, const TruthSettings& s) : cell_(cell), s_(s) {
  bodies_.reserve(cell.objects.size() + 1);
  Body table;
  table.name = "table";
  table.table = true;
  table.shapes0 = cell.table;
  bodies_.push_back(std::move(table));
  for (const auto& o : cell.objects) {
    Body b;
    b.name = o.name;
    b.shapes0 = o.shapes;
    b.frame0 = b.frame = o.pose;
    if (!o.graspPoints.empty()) b.grasp0 = o.graspPoints.front();
    for (std::size_t k = 0; k < o.shapes.size(); ++k)
      if (o.shapes[k].kind == worldgen::ShapeKind::Capsule && o.name == "stand") b.hookChildren.push_back(static_cast<int>(k));
    bodies_.push_back(std::move(b));
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    Body& b = bodies_[i];
    b.shape = std::make_unique<BodyShape>(b.shapes0, b.frame0);
    b.object = std::make_unique<btCollisionObject>();
    b.object->setCollisionShape(b.shape->compound());
    b.object->setWorldTransform(toBullet(b.frame));
    b.object->setUserIndex(static_cast<int>(i));
    world_.addCollisionObject(b.object.get());
  }
  namespace g = plan::gripper;
  std::vector<BodyShape::LocalBox> hand = {{g::palm().centre, g::palm().half}};
  for (const auto& f : g::fingers()) hand.push_back({f.centre, f.half});
  handShape_ = std::make_unique<BodyShape>(hand);
  hand_.setCollisionShape(handShape_->compound());
  hand_.setUserIndex(kGripper);
  closingShape_ = std::make_unique<BodyShape>(std::vector<BodyShape::LocalBox>{{g::closingVolume().centre, g::closingVolume().half}});
  closing_.setCollisionShape(closingShape_->compound());
  closing_.setUserIndex(kGripper);
  world_.updateAabbs();
}

void TruthSim::place(int body, const Eigen::Isometry3d& frame) {
  Body& b = bodies_[static_cast<std::size_t>(body)];
  b.frame = frame;
  b.object->setWorldTransform(toBullet(frame));
  world_.updateSingleAabb(b.object.get());
}

void TruthSim::setTool(const Eigen::Vector3d& tcp, const Eigen::Matrix3d& rotation) {
  tcp_ = tcp;
  rotation_ = rotation;
  const Eigen::Isometry3d t = tool();
  hand_.setWorldTransform(toBullet(t));
  closing_.setWorldTransform(toBullet(t));
  if (held_ >= 0) place(held_, t * heldOffset_);
}

std::vector<Hit> TruthSim::touching(btCollisionObject& object, double within) {
  Collector c;
  c.self = &object;
  c.m_closestDistanceThreshold = within;
  world_.contactTest(&object, c);
  std::vector<Hit> out;
  for (const auto& h : c.hits)
    if (h.distance < within) out.push_back(h);
  return out;
}

// The contacts of the hand and of the held object with everything else, at the current pose.
std::vector<Contact> TruthSim::contactsHere() {
  ++v_.samples;
  std::vector<Contact> out;
  for (const auto& h : touching(hand_, -s_.penetrationM))
    if (h.other != held_) out.push_back({kGripper, h.other, -h.distance, h.point});
  if (held_ >= 0)
    for (const auto& h : touching(*bodies_[static_cast<std::size_t>(held_)].object, -s_.penetrationM))
      out.push_back({held_, h.other, -h.distance, h.point});
  return out;
}

// The object the fingers would close on here: the deepest in the closing volume, never the table.
int TruthSim::graspTarget() {
  if (!tcp_) return -1;
  int best = -1;
  double deepest = 0;
  for (const auto& h : touching(closing_, -s_.penetrationM)) {
    if (h.other < 0 || bodies_[static_cast<std::size_t>(h.other)].table) continue;
    if (-h.distance > deepest) deepest = -h.distance, best = h.other;
  }
  return best;
}

std::set<int> TruthSim::touchedBy(int body) {
  std::set<int> out;
  for (const auto& h : touching(*bodies_[static_cast<std::size_t>(body)].object, s_.touchM))
    if (h.other >= 0) out.insert(h.other);
  return out;
}

// Drops the contacts the step needs (see the header), then fails on the first one left.
bool TruthSim::judge(std::vector<Contact> contacts, const plan::PlanStep& step, std::size_t index,
                     const plan::Plan& plan) {
  std::set<Pair> allowed;
  if (held_ >= 0 && lastGrasped_ == held_)
    for (int s : graspSupports_) allowed.insert({held_, s});
  if (held_ < 0 && lastReleased_ >= 0) allowed.insert({kGripper, lastReleased_});
  const plan::PlanStep* next = index + 1 < plan.steps.size() ? &plan.steps[index + 1] : nullptr;
  const bool nextParses = next && next->parse.ok();
  if (nextParses && next->parse.action->kind == plan::ActionKind::Grasp && held_ < 0) {
    const int target = graspTarget();
    if (target >= 0) allowed.insert({kGripper, target});
  }
  if (nextParses && next->parse.action->kind == plan::ActionKind::Release && held_ >= 0)
    for (int s : touchedBy(held_)) allowed.insert({held_, s});
  for (const auto& c : contacts) {
    if (allowed.count({c.a, c.b})) continue;
    TruthCollision hit{step.id, nameOf(c.a), nameOf(c.b), c.point, c.depth};
    v_.collision = hit;
    return fail("step " + step.id + " (" + step.actionText + "): the " + hit.bodyA + " hits the " + hit.bodyB +
                " at " + point(c.point) + " (" + formatFixed(c.depth * 1000, 1) + " mm deep)");
  }
  return true;
}

bool TruthSim::motion(const Eigen::Vector3d& tcp, const Eigen::Matrix3d& rotation, const plan::PlanStep& step,
                      std::size_t index, const plan::Plan& plan) {
  if (s_.reachable) {
    const std::string why = s_.reachable(tcp, rotation);
    if (!why.empty()) return fail("step " + step.id + " (" + step.actionText + "): the arm cannot reach it: " + why);
  }
  std::vector<Contact> contacts;
  if (!tcp_) {
    // The arm's own motion from its home to the plan's first pose is not the plan's: only the
    // pose itself is checked.
    setTool(tcp, rotation);
    contacts = contactsHere();
  } else {
    const Eigen::Vector3d from = *tcp_;
    const Eigen::Quaterniond q0(rotation_), q1(rotation);
    const double angleDeg = q0.angularDistance(q1) * 180 / 3.14159265358979323846;
    const int n = std::max({1, static_cast<int>(std::ceil((tcp - from).norm() / s_.pathStepM)),
                            static_cast<int>(std::ceil(angleDeg / s_.rotationStepDeg))});
    for (int k = 1; k <= n && n <= 100000; ++k) {
      const double t = static_cast<double>(k) / n;
      setTool(from + t * (tcp - from), q0.slerp(t, q1).toRotationMatrix());
      auto here = contactsHere();
      contacts.insert(contacts.end(), here.begin(), here.end());
      if (contacts.size() > 64) break;  // enough to judge: the first disallowed one stops the run
    }
  }
  return judge(std::move(contacts), step, index, plan);
}

void TruthSim::grasp(const plan::PlanStep& step) {
  if (held_ >= 0) {
    v_.events.push_back("step " + step.id + ": grasp while holding the " + nameOf(held_) + " (no change)");
    return;
  }
  const int target = graspTarget();
  lastReleased_ = -1;
  if (target < 0) {
    v_.events.push_back("step " + step.id + ": the gripper closes on nothing" +
                        (tcp_ ? " at " + point(*tcp_) : std::string(" (it has not moved yet)")));
    return;
  }
  graspSupports_ = touchedBy(target);
  held_ = lastGrasped_ = target;
  heldOffset_ = tool().inverse() * bodies_[static_cast<std::size_t>(target)].frame;
  bodies_[static_cast<std::size_t>(target)].atRest = true;
  v_.events.push_back("step " + step.id + ": the gripper closes on the " + nameOf(target));
}

void TruthSim::release(const plan::PlanStep& step) {
  if (held_ < 0) {
    v_.events.push_back("step " + step.id + ": release with nothing held");
    lastReleased_ = -1;
    return;
  }
  const int body = held_;
  held_ = -1;
  lastGrasped_ = -1;
  lastReleased_ = body;
  const Eigen::Vector3d before = bodies_[static_cast<std::size_t>(body)].frame.translation();
  settle(body);
  const Body& b = bodies_[static_cast<std::size_t>(body)];
  std::string on;
  for (int s : touchedBy(body)) on += (on.empty() ? "" : ", ") + nameOf(s);
  v_.events.push_back("step " + step.id + ": released the " + b.name + "; after " + formatFixed(s_.settleS, 1) + " s it " +
                      (b.atRest ? std::string("rests") : "is still moving (" + formatFixed(b.speed, 3) + " m/s, " + formatFixed(b.spin, 2) + " rad/s)") + " " + formatFixed((b.frame.translation() - before).norm() * 100, 1) +
                      " cm from where it was let go, touching " + (on.empty() ? std::string("nothing") : on));
  // Set down, not dropped: an object let go in the air (or that tips off what it was put on)
  // falls; a task that needs it put somewhere does not count a fall as the placement.
  const double fall = before.z() - b.frame.translation().z();
  if (fall > kMaxFallM)
    fail("step " + step.id + ": the " + b.name + " fell " + formatFixed(fall * 100, 1) +
         " cm after the release: dropped, not set down");
}

// The released object alone is dynamic; everything else is static where it is now.
void TruthSim::settle(int index) {
  Body& b = bodies_[static_cast<std::size_t>(index)];
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld dynamics(&dispatcher, &broadphase, &solver, &config);
  dynamics.setGravity(btVector3(0, 0, -9.81));
  std::vector<std::unique_ptr<btRigidBody>> statics;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (static_cast<int>(i) == index) continue;
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, bodies_[i].shape->compound());
    info.m_startWorldTransform = toBullet(bodies_[i].frame);
    info.m_friction = kFriction;
    info.m_rollingFriction = kRollingFriction;
    statics.push_back(std::make_unique<btRigidBody>(info));
    dynamics.addRigidBody(statics.back().get());
  }
  btCompoundShape* compound = b.shape->compound();
  const int n = compound->getNumChildShapes();
  std::vector<btScalar> masses(static_cast<std::size_t>(n));
  double mass = 0;
  for (int i = 0; i < n; ++i) {
    masses[static_cast<std::size_t>(i)] = s_.densityKgM3 * b.shape->childVolumes()[static_cast<std::size_t>(i)];
    mass += masses[static_cast<std::size_t>(i)];
  }
  btTransform principal;
  btVector3 inertia;
  compound->calculatePrincipalAxisTransform(masses.data(), principal, inertia);
  btCompoundShape centred(false, n);
  for (int i = 0; i < n; ++i)
    centred.addChildShape(principal.inverse() * compound->getChildTransform(i), compound->getChildShape(i));
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, &centred, inertia);
  info.m_startWorldTransform = toBullet(b.frame) * principal;
  info.m_friction = kFriction;
  info.m_rollingFriction = kRollingFriction;
  info.m_spinningFriction = kRollingFriction;
  info.m_linearDamping = 0.05;
  info.m_angularDamping = 0.1;
  btRigidBody body(info);
  body.setActivationState(DISABLE_DEACTIVATION);
  dynamics.addRigidBody(&body);
  // At rest: it moved less than the rest speeds allow over the last quarter of the settle.
  const int steps = static_cast<int>(std::lround(s_.settleS / s_.timeStepS));
  const int window = std::max(1, steps / 4);
  btTransform earlier = body.getWorldTransform();
  for (int k = 0; k < steps; ++k) {
    if (k == steps - window) earlier = body.getWorldTransform();
    dynamics.stepSimulation(static_cast<btScalar>(s_.timeStepS), 0);
  }
  const btTransform last = body.getWorldTransform();
  place(index, fromBullet(last * principal.inverse()));
  const double span = window * s_.timeStepS;
  b.speed = (last.getOrigin() - earlier.getOrigin()).length() / span;
  b.spin = last.getRotation().angleShortestPath(earlier.getRotation()) / span;
  b.atRest = b.speed < s_.restSpeedMps && b.spin < s_.restSpinRadps;
  dynamics.removeRigidBody(&body);
  for (auto& r : statics) dynamics.removeRigidBody(r.get());
}

int TruthSim::bodyNamed(const std::string& name) const {
  const std::string want = plan::normalizedObjectName(name);
  for (std::size_t i = 1; i < bodies_.size(); ++i)
    if (plan::normalizedObjectName(bodies_[i].name) == want) return static_cast<int>(i);
  return -1;
}

// move_to('name') goes to the object's grasp point where the object is now.
std::optional<Eigen::Vector3d> TruthSim::objectTarget(const std::string& name) const {
  const int i = bodyNamed(name);
  if (i < 0) return std::nullopt;
  const Body& b = bodies_[static_cast<std::size_t>(i)];
  return b.motion() * b.grasp0.value_or(b.frame0.translation());
}

void TruthSim::goals() {
  if (!cell_.goal.is_array() || cell_.goal.empty()) {
    v_.goals.push_back({"the task's goal", false, "the cell states no goal"});
    return;
  }
  for (const auto& g : cell_.goal) {
    const std::string kind = g.is_object() ? g.value("kind", "") : "";
    const std::string object = g.is_object() ? g.value("object", "") : "";
    const int o = bodyNamed(object);
    TruthGoal goal;
    if (o < 0) {
      v_.goals.push_back({kind + " " + object, false, "no such object in the cell"});
      continue;
    }
    const Body& b = bodies_[static_cast<std::size_t>(o)];
    std::string state;
    if (o == held_) state = "it is still in the gripper";
    else if (!b.atRest) state = "it did not come to rest";
    if (kind == "hang") {
      const std::string supportName = g.value("support", "");
      const int s = bodyNamed(supportName);
      goal.description = object + " hangs on the " + supportName + "'s hook";
      if (s < 0) {
        goal.detail = "no " + supportName + " in the cell";
      } else if (state.empty()) {
        bool onHook = false, onTable = false;
        for (const auto& h : touching(*b.object, s_.touchM)) {
          if (h.other == s && std::count(bodies_[static_cast<std::size_t>(s)].hookChildren.begin(),
                                         bodies_[static_cast<std::size_t>(s)].hookChildren.end(), h.otherChild))
            onHook = true;
          if (h.other == 0) onTable = true;
        }
        goal.met = onHook && !onTable;
        goal.detail = onHook ? (onTable ? "it touches the hook but rests on the table" : "it rests on the hook")
                             : "it does not touch the hook";
      } else {
        goal.detail = state;
      }
    } else if (kind == "at") {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      const nlohmann::json& pj = g.value("point", nlohmann::json());
      const bool hasPoint = pj.is_array() && pj.size() == 3 && pj[0].is_number() && pj[1].is_number() && pj[2].is_number();
      if (hasPoint) p = {pj[0].get<double>(), pj[1].get<double>(), pj[2].get<double>()};
      goal.description = object + " at " + point(p);
      // The generator states Task 2's destination as the bridge's place and Task 3's as the base
      // centre: the nearer of the object's frame origin and its grasp point counts.
      const Eigen::Vector3d origin = b.frame.translation();
      const Eigen::Vector3d gripNow = b.motion() * b.grasp0.value_or(b.frame0.translation());
      const double d = std::min((origin - p).norm(), (gripNow - p).norm());
      if (!hasPoint) goal.detail = "the goal names no point";
      else if (!state.empty()) goal.detail = state;
      else goal.met = d <= s_.goalToleranceM, goal.detail = "it rests " + formatFixed(d * 100, 1) + " cm from it";
    } else if (kind == "on") {
      const std::string supportName = g.value("support", "");
      const int s = bodyNamed(supportName);
      goal.description = object + " on the " + supportName;
      if (s < 0) {
        goal.detail = "no " + supportName + " in the cell";
      } else if (!state.empty()) {
        goal.detail = state;
      } else {
        // The support's footprint now, grown by the tolerance: the region of the user's hand.
        const Body& sb = bodies_[static_cast<std::size_t>(s)];
        Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
        for (const auto& shape : sb.shapes0) {
          const worldgen::Shape now = shape.transformed(sb.motion());
          const Eigen::Vector3d c = now.boundCentre();
          const double r = now.kind == worldgen::ShapeKind::Box ? 0 : now.boundRadius();
          if (now.kind == worldgen::ShapeKind::Box) {
            for (int corner = 0; corner < 8; ++corner) {
              const Eigen::Vector3d local((corner & 1 ? 1 : -1) * now.half.x(), (corner & 2 ? 1 : -1) * now.half.y(),
                                          (corner & 4 ? 1 : -1) * now.half.z());
              const Eigen::Vector2d q = (now.pose * local).head<2>();
              lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
            }
          } else {
            lo = lo.cwiseMin(c.head<2>() - Eigen::Vector2d::Constant(r));
            hi = hi.cwiseMax(c.head<2>() + Eigen::Vector2d::Constant(r));
          }
        }
        const Eigen::Vector2d at = b.frame.translation().head<2>();
        const double t = s_.goalToleranceM;
        goal.met = at.x() >= lo.x() - t && at.x() <= hi.x() + t && at.y() >= lo.y() - t && at.y() <= hi.y() + t;
        goal.detail = std::string(goal.met ? "it rests over" : "it rests outside") + " the " + supportName + "'s region";
      }
    } else {
      goal.description = kind + " " + object;
      goal.detail = "a goal kind the simulation does not know";
    }
    v_.goals.push_back(goal);
  }
}

TruthVerdict TruthSim::run(const plan::Plan& plan) {
  v_.success = true;
  if (plan.steps.empty()) fail("the plan has no steps");
  for (std::size_t i = 0; i < plan.steps.size() && v_.success; ++i) {
    const plan::PlanStep& step = plan.steps[i];
    if (!step.parse.ok()) {
      fail("step " + step.id + " ('" + step.actionText.substr(0, 80) + "') is no action the robot can run");
      break;
    }
    const plan::Action& a = *step.parse.action;
    switch (a.kind) {
      case plan::ActionKind::MoveTo: {
        std::optional<Eigen::Vector3d> target = a.position;
        if (!target && !a.object.empty()) target = objectTarget(a.object);
        if (!target || !target->allFinite()) {
          fail("step " + step.id + " (" + step.actionText + "): no such place in the cell");
          break;
        }
        motion(*target, rotation_, step, i, plan);
        break;
      }
      case plan::ActionKind::Rotate: {
        const Eigen::Matrix3d to = rotation_ * plan::rotationMatrix(a.rotation.value_or(plan::Rotation{}));
        if (!tcp_) rotation_ = to;
        else motion(*tcp_, to, step, i, plan);
        break;
      }
      case plan::ActionKind::Grasp: grasp(step); break;
      case plan::ActionKind::Release: release(step); break;
    }
    if (v_.success) ++v_.stepsRun;
  }
  if (!v_.success) return v_;
  goals();
  for (const auto& g : v_.goals)
    if (!g.met) fail("goal not reached: " + g.description + ": " + g.detail);
  return v_;
}

}  // namespace

nlohmann::json TruthVerdict::toJson() const {
  nlohmann::json goalList = nlohmann::json::array();
  for (const auto& g : goals) goalList.push_back({{"goal", g.description}, {"met", g.met}, {"detail", g.detail}});
  nlohmann::json j = {{"simulation", kSimulationLabel}, {"success", success}, {"reason", reason},
                      {"goals", goalList}, {"events", events}, {"steps_run", stepsRun}, {"samples", samples}};
  if (collision)
    j["collision"] = {{"step_id", collision->stepId}, {"bodies", {collision->bodyA, collision->bodyB}},
                      {"point", {collision->point.x(), collision->point.y(), collision->point.z()}},
                      {"depth_m", collision->depthM}};
  return j;
}

TruthVerdict simulatePlan(const worldgen::WorkCell& cell, const plan::Plan& plan, const TruthSettings& settings) {
  TruthSim sim(cell, settings);
  return sim.run(plan);
}

}  // namespace gw::physics

#include "robot/arm_model.h"

#include "plan/gripper.h"

#include "plan/format.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>

namespace gw::robot {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRandomStarts = 40;
constexpr unsigned kRestartSeed = 20240611u;  // fixed: the same question gets the same answer

Eigen::Isometry3d toEigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()[r] = f.p(r);
  }
  return t;
}

KDL::Frame toKdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& m = t.linear();
  return KDL::Frame(KDL::Rotation(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0),
                                  m(2, 1), m(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

bool movable(const KDL::Segment& s) { return s.getJoint().getType() != KDL::Joint::Fixed; }

// A revolute joint of the modified DH convention: the joint turns about the z axis of the frame
// DH_Craig1989(a, alpha, d, 0), through its origin, so the segment's tip is link frame i itself.
KDL::Segment dhSegment(const std::string& link, const std::string& joint, double a, double alpha,
                       double d) {
  const KDL::Frame f = KDL::Frame::DH_Craig1989(a, alpha, d, 0.0);
  return KDL::Segment(link, KDL::Joint(joint, f.p, f.M.UnitZ(), KDL::Joint::RotAxis), f);
}

// The TCP position at `q`, without the solver's allocations (the reach search calls it often).
Eigen::Vector3d tcpPosition(const KDL::Chain& chain, const Eigen::VectorXd& q) {
  KDL::Frame f = KDL::Frame::Identity();
  int j = 0;
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = chain.getSegment(s);
    f = f * seg.pose(movable(seg) ? q[j++] : 0.0);
  }
  return {f.p.x(), f.p.y(), f.p.z()};
}

double orientationError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// A pose drawn uniformly within the limits (within a turn for an endless joint).
Eigen::VectorXd randomPose(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           std::mt19937& rng) {
  Eigen::VectorXd q(lower.size());
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double lo = std::isfinite(lower[j]) ? lower[j] : -kPi;
    const double hi = std::isfinite(upper[j]) ? upper[j] : kPi;
    q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

constexpr int kAscentRounds = 64;

// The farthest the TCP gets from `from`: the best of many samples, each of the best few refined
// by coordinate ascent within the limits.
double farthestReach(const KDL::Chain& chain, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper, const Eigen::Vector3d& from) {
  std::mt19937 rng(kRestartSeed);
  auto distance = [&](const Eigen::VectorXd& q) { return (tcpPosition(chain, q) - from).norm(); };
  std::vector<std::pair<double, Eigen::VectorXd>> samples;
  for (int i = 0; i < 3000; ++i) {
    Eigen::VectorXd q = randomPose(lower, upper, rng);
    samples.emplace_back(distance(q), std::move(q));
  }
  std::partial_sort(samples.begin(), samples.begin() + 8, samples.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  double reach = 0;
  for (int k = 0; k < 8; ++k) {
    auto [best, q] = samples[static_cast<std::size_t>(k)];
    for (double step = 0.2; step > 1e-5; step /= 2) {
      // At most kAscentRounds sweeps a step size: along a narrow ridge of a long arm the sweeps
      // zig-zag by tiny gains (a fuzzed 15 m Panda variant took 324,160 sweeps, 0.85 s, where
      // the stock Panda takes 242 in all); the finer steps after it go on from there.
      int rounds = 0;
      for (bool improved = true; improved && rounds < kAscentRounds; ++rounds) {
        improved = false;
        for (Eigen::Index j = 0; j < q.size(); ++j)
          for (double sign : {-1.0, 1.0}) {
            Eigen::VectorXd t = q;
            t[j] = std::clamp(t[j] + sign * step, lower[j], upper[j]);
            const double d = distance(t);
            if (d > best + 1e-12) best = d, q = t, improved = true;
          }
      }
    }
    reach = std::max(reach, best);
  }
  return reach;
}

}  // namespace

ArmModel ArmModel::panda() {
  struct Row {
    double a, d, alpha, lower, upper, velocity;
  };
  // Franka's table: a, d and alpha of each row are a_{i-1}, d_i and alpha_{i-1}.
  static const Row rows[7] = {
      {0, 0.333, 0, -2.8973, 2.8973, 2.175},         {0, 0, -kPi / 2, -1.7628, 1.7628, 2.175},
      {0, 0.316, kPi / 2, -2.8973, 2.8973, 2.175},   {0.0825, 0, kPi / 2, -3.0718, -0.0698, 2.175},
      {-0.0825, 0.384, -kPi / 2, -2.8973, 2.8973, 2.61}, {0, 0, kPi / 2, -0.0175, 3.7525, 2.61},
      {0.088, 0, kPi / 2, -2.8973, 2.8973, 2.61}};
  auto chain = std::make_shared<KDL::Chain>();
  ArmModel m;
  m.name_ = "Franka Emika Panda";
  m.lower_.resize(7), m.upper_.resize(7), m.maxVelocity_.resize(7);
  for (int i = 0; i < 7; ++i) {
    const Row& r = rows[i];
    const std::string n = std::to_string(i + 1);
    chain->addSegment(dhSegment("panda_link" + n, "panda_joint" + n, r.a, r.alpha, r.d));
    m.jointNames_.push_back("panda_joint" + n);
    m.revolute_.push_back(true);
    m.lower_[i] = r.lower, m.upper_[i] = r.upper, m.maxVelocity_[i] = r.velocity;
  }
  chain->addSegment(KDL::Segment("panda_link8", KDL::Joint(KDL::Joint::Fixed),
                                 KDL::Frame::DH_Craig1989(0, 0, 0.107, 0)));
  chain->addSegment(KDL::Segment("panda_hand", KDL::Joint(KDL::Joint::Fixed),
                                 KDL::Frame(KDL::Rotation::RotZ(-kPi / 4))));
  chain->addSegment(KDL::Segment("panda_hand_tcp", KDL::Joint(KDL::Joint::Fixed),
                                 KDL::Frame(KDL::Vector(0, 0, 0.1034))));
  m.chain_ = std::move(chain);
  m.home_.resize(7);
  m.home_ << 0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4;
  // Link 0 and the column of link 1 (about 0.1 m in radius up to the shoulder).
  m.workspace_ = Workspace{0.0, 0.1, 0.333};
  m.finish();
  return m;
}

void ArmModel::finish() {
  linkNames_ = {"base"};
  for (unsigned s = 0; s < chain_->getNrOfSegments(); ++s)
    linkNames_.push_back(chain_->getSegment(s).getName());
  // The second joint's origin at the zero pose (on the first joint's axis for most arms).
  shoulder_.setZero();
  KDL::Frame f = KDL::Frame::Identity();
  int seen = 0;
  for (unsigned s = 0; s < chain_->getNrOfSegments() && seen < 2; ++s) {
    const KDL::Segment& seg = chain_->getSegment(s);
    if (movable(seg)) {
      ++seen;
      const KDL::Vector o = f * seg.getJoint().JointOrigin();
      shoulder_ = {o.x(), o.y(), o.z()};
    }
    f = f * seg.pose(0.0);
  }
  reach_ = farthestReach(*chain_, lower_, upper_, shoulder_);
}

Status ArmModel::setHome(const Eigen::VectorXd& q) {
  if (q.size() != joints())
    return makeError(name_ + ": a home pose needs " + std::to_string(joints()) + " joint values, not " +
                     std::to_string(q.size()));
  if (!withinLimits(q)) return makeError(name_ + ": the home pose is outside the joint limits");
  home_ = q;
  return {};
}

Eigen::Isometry3d ArmModel::forward(const Eigen::VectorXd& q) const {
  assert(q.size() == joints());
  KDL::ChainFkSolverPos_recursive fk(*chain_);
  KDL::JntArray jq(static_cast<unsigned>(joints()));
  jq.data = q;
  KDL::Frame f;
  fk.JntToCart(jq, f);
  return toEigen(f);
}

std::vector<Eigen::Isometry3d> ArmModel::linkFrames(const Eigen::VectorXd& q) const {
  if (q.size() != joints()) return {};
  std::vector<Eigen::Isometry3d> frames{Eigen::Isometry3d::Identity()};
  KDL::Frame f = KDL::Frame::Identity();
  int j = 0;
  for (unsigned s = 0; s < chain_->getNrOfSegments(); ++s) {
    const KDL::Segment& seg = chain_->getSegment(s);
    f = f * seg.pose(movable(seg) ? q[j++] : 0.0);
    frames.push_back(toEigen(f));
  }
  return frames;
}

bool ArmModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != joints() || !q.allFinite()) return false;
  for (int j = 0; j < joints(); ++j)
    if (q[j] < lower_[j] - tolerance || q[j] > upper_[j] + tolerance) return false;
  return true;
}

bool ArmModel::fitLimits(Eigen::VectorXd& q) const {
  if (!q.allFinite()) return false;
  for (int j = 0; j < joints(); ++j) {
    if (revolute_[static_cast<std::size_t>(j)]) {
      if (q[j] < lower_[j]) q[j] += 2 * kPi * std::ceil((lower_[j] - q[j]) / (2 * kPi));
      if (q[j] > upper_[j]) q[j] -= 2 * kPi * std::ceil((q[j] - upper_[j]) / (2 * kPi));
    }
    if (q[j] < lower_[j] || q[j] > upper_[j]) return false;
  }
  return true;
}

std::string ArmModel::workspaceRefusal(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return "the target pose is not a finite number";
  const Workspace& w = workspace_;
  if (w.floorZ && p.z() < *w.floorZ)
    return plan::formatPoint(p) + " is below the surface the arm stands on (z = " +
           plan::formatNumber(*w.floorZ) + " m in the base frame)";
  if (w.columnRadius > 0 && p.z() < w.columnTop && p.head<2>().norm() < w.columnRadius)
    return plan::formatPoint(p) + " is inside the arm's base (within " +
           plan::formatNumber(w.columnRadius) + " m of its axis, below " +
           plan::formatNumber(w.columnTop) + " m)";
  return {};
}

std::optional<Eigen::VectorXd> ArmModel::solveFrom(const Eigen::VectorXd& start,
                                                   const Eigen::Isometry3d& target) const {
  const KDL::Frame goal = toKdl(target);
  const auto n = static_cast<unsigned>(joints());
  KDL::JntArray q0(n), q(n);
  q0.data = start;
  auto accept = [&](Eigen::VectorXd sol) -> std::optional<Eigen::VectorXd> {
    if (!fitLimits(sol)) return std::nullopt;
    const Eigen::Isometry3d got = forward(sol);
    if ((got.translation() - target.translation()).norm() >= kIkPositionTolerance ||
        orientationError(got.linear(), target.linear()) >= kIkOrientationTolerance)
      return std::nullopt;
    return sol;
  };
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0.5, 0.5, 0.5;  // a radian of tool error counts as half a metre
  KDL::ChainIkSolverPos_LMA lma(*chain_, weights, 1e-9, 300);
  lma.CartToJnt(q0, goal, q);
  if (auto sol = accept(q.data)) return sol;
  // LMA ignores limits: from its answer clamped into them, Newton-Raphson with limits may still
  // find a pose the limits allow.
  KDL::JntArray lo(n), hi(n);
  lo.data = lower_, hi.data = upper_;
  Eigen::VectorXd clamped = q.data.allFinite() ? q.data : start;
  fitLimits(clamped);
  q0.data = clamped.cwiseMax(lower_).cwiseMin(upper_);
  KDL::ChainFkSolverPos_recursive fk(*chain_);
  KDL::ChainIkSolverVel_pinv ikVel(*chain_);
  KDL::ChainIkSolverPos_NR_JL nrJl(*chain_, lo, hi, fk, ikVel, 150, 1e-8);
  if (nrJl.CartToJnt(q0, goal, q) >= 0) return accept(q.data);
  return std::nullopt;
}

Result<Eigen::VectorXd> ArmModel::inverse(const Eigen::Isometry3d& target,
                                          const Eigen::VectorXd& seed) const {
  const Eigen::Vector3d p = target.translation();
  if (auto why = workspaceRefusal(p); !why.empty()) return makeError(why);
  if (!target.linear().allFinite()) return makeError("the target orientation is not finite");
  const double distance = (p - shoulder_).norm();
  if (distance > reach_)
    return makeError(plan::formatPoint(p) + " is " + plan::formatNumber(distance) +
                     " m from the shoulder, beyond the arm's reach of " +
                     plan::formatNumber(reach_) + " m");
  std::vector<Eigen::VectorXd> starts;
  if (seed.size() == joints() && seed.allFinite())
    starts.push_back(seed.cwiseMax(lower_).cwiseMin(upper_));
  starts.push_back(home_);
  std::mt19937 rng(kRestartSeed);
  for (int k = 0; k < kRandomStarts; ++k) starts.push_back(randomPose(lower_, upper_, rng));
  for (const auto& start : starts)
    if (auto q = solveFrom(start, target)) return *q;
  return makeError("no joint solution within the limits puts the tool at " + plan::formatPoint(p) +
                   " in that orientation (" + plan::formatNumber(distance) +
                   " m from the shoulder, " + std::to_string(starts.size()) + " starts tried)");
}

Eigen::Isometry3d toolPose(const Eigen::Vector3d& p, const Eigen::Matrix3d& toolRotation) {
  // Top-down: the tool turned half a turn about base x, so its z points down and its x forward.
  return plan::gripper::toolPose(p, toolRotation);
}

ReachabilityCheck reachabilityCheck(std::shared_ptr<const ArmModel> model) {
  struct LastSolution {
    std::mutex mutex;
    Eigen::VectorXd q;
  };
  auto last = std::make_shared<LastSolution>();
  if (model) last->q = model->home();
  return [model, last](const Eigen::Vector3d& target, const Eigen::Matrix3d& toolRotation) {
    if (!model) return std::string("no arm model is loaded");
    Eigen::VectorXd seed;
    {
      std::lock_guard<std::mutex> lock(last->mutex);
      seed = last->q;
    }
    auto q = model->inverse(toolPose(target, toolRotation), seed);
    if (!q) return q.error();
    std::lock_guard<std::mutex> lock(last->mutex);
    last->q = *q;
    return std::string();
  };
}

}  // namespace gw::robot

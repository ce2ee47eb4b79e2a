// ArmModel::fromUrdf: an arm read from a URDF file through urdfdom, its chain built here as
// kdl_parser builds it (kdl_parser's ROS libraries cost every command ~40 shared libraries at
// start-up, docs/install.md).
#include "robot/arm_model.h"

#include "core/files.h"

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::robot {

namespace {

constexpr std::uint64_t kMaxUrdfBytes = 16u << 20;
constexpr double kDefaultVelocity = 1.0;  // rad/s or m/s where the URDF gives none

std::string linkList(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::vector<std::string> names;
  for (const auto& l : links) names.push_back(l->name);
  std::sort(names.begin(), names.end());
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 12; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 12) out += ", ...";
  return out;
}

// The URDF joints from `base` down to `tip`, base first; empty when `tip` is not below `base`.
std::vector<urdf::JointConstSharedPtr> jointsBetween(const urdf::ModelInterface& model,
                                                     const std::string& base,
                                                     const std::string& tip) {
  std::vector<urdf::JointConstSharedPtr> joints;
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  while (link && link->name != base) {
    if (!link->parent_joint || joints.size() > 10000) return {};
    joints.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  if (!link) return {};
  std::reverse(joints.begin(), joints.end());
  return joints;
}

KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// The KDL joint of a URDF joint, as kdl_parser makes it: at the joint's origin in the parent
// link's frame, about (or along) its axis turned into that frame; fixed joints do not move.
KDL::Joint toKdl(const urdf::Joint& j) {
  const KDL::Frame origin = toKdl(j.parent_to_joint_origin_transform);
  const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, origin.p, origin.M * axis, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j.name, origin.p, origin.M * axis, KDL::Joint::TransAxis);
    default:
      return KDL::Joint(j.name, KDL::Joint::None);
  }
}

}  // namespace

Result<ArmModel> ArmModel::fromUrdf(const std::string& path, const std::string& baseLink,
                                    const std::string& tipLink) {
  auto xml = readFile(path, kMaxUrdfBytes);
  if (!xml) return Error{xml.error()};
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(*xml);
  if (!model)
    return makeError(path + ": not a URDF robot description (malformed XML, or a <robot> "
                            "element urdfdom does not accept)");
  for (const std::string* link : {&baseLink, &tipLink})
    if (!model->getLink(*link))
      return makeError(path + ": robot '" + model->getName() + "' has no link named '" + *link +
                       "' (links: " + linkList(*model) + ")");
  const auto urdfJoints = jointsBetween(*model, baseLink, tipLink);
  if (urdfJoints.empty())
    return makeError(path + ": no chain runs from '" + baseLink + "' down to '" + tipLink +
                     "' (the tip must be a descendant of the base)");
  // One segment per joint from the base down: the child link, moved by the joint, placed at the
  // joint's origin.
  auto chain = std::make_shared<KDL::Chain>();
  for (const auto& j : urdfJoints)
    chain->addSegment(KDL::Segment(j->child_link_name, toKdl(*j), toKdl(j->parent_to_joint_origin_transform)));

  ArmModel m;
  m.name_ = model->getName();
  std::vector<double> lower, upper, velocity;
  for (const auto& j : urdfJoints) {
    if (j->type == urdf::Joint::FIXED) continue;
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS &&
        j->type != urdf::Joint::PRISMATIC)
      return makeError(path + ": joint '" + j->name +
                       "' is floating, planar or of an unknown type; an arm's chain may hold "
                       "only revolute, continuous, prismatic and fixed joints");
    const bool continuous = j->type == urdf::Joint::CONTINUOUS;
    const double inf = std::numeric_limits<double>::infinity();
    double lo = continuous ? -inf : 0, hi = continuous ? inf : 0;
    if (!continuous) {
      if (!j->limits || !(j->limits->lower <= j->limits->upper))
        return makeError(path + ": joint '" + j->name + "' has no valid <limit lower upper>");
      lo = j->limits->lower, hi = j->limits->upper;
    }
    const double v = j->limits && j->limits->velocity > 0 ? j->limits->velocity : kDefaultVelocity;
    m.jointNames_.push_back(j->name);
    m.revolute_.push_back(j->type != urdf::Joint::PRISMATIC);
    lower.push_back(lo), upper.push_back(hi), velocity.push_back(v);
  }
  if (lower.empty() || lower.size() != chain->getNrOfJoints())
    return makeError(path + ": the chain from '" + baseLink + "' to '" + tipLink + "' has " +
                     std::to_string(chain->getNrOfJoints()) + " movable joints; an arm needs at "
                     "least one");
  m.chain_ = std::move(chain);
  const auto n = static_cast<Eigen::Index>(lower.size());
  m.lower_ = Eigen::Map<const Eigen::VectorXd>(lower.data(), n);
  m.upper_ = Eigen::Map<const Eigen::VectorXd>(upper.data(), n);
  m.maxVelocity_ = Eigen::Map<const Eigen::VectorXd>(velocity.data(), n);
  m.home_ = Eigen::VectorXd::Zero(n).cwiseMax(m.lower_).cwiseMin(m.upper_);
  m.workspace_ = Workspace{0.0, 0.0, 0.0};
  m.finish();
  return m;
}

}  // namespace gw::robot

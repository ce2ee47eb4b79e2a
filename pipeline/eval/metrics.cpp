#include "eval/metrics.h"

#include "plan/scene.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

namespace gw::eval {

namespace {

using Voxel = std::tuple<long, long, long>;

std::set<Voxel> voxelsOf(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& shift, double voxel) {
  std::set<Voxel> out;
  for (const auto& p : points) {
    const Eigen::Vector3d q = (p + shift) / voxel;
    out.emplace(std::lround(std::floor(q.x())), std::lround(std::floor(q.y())), std::lround(std::floor(q.z())));
  }
  return out;
}

}  // namespace

double objectSize(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

double shiftedIou(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& shift, double voxel) {
  if (points.empty() || !(voxel > 0)) return 0;
  const auto a = voxelsOf(points, Eigen::Vector3d::Zero(), voxel);
  const auto b = voxelsOf(points, shift, voxel);
  std::size_t common = 0;
  for (const auto& v : a) common += b.count(v);
  const std::size_t united = a.size() + b.size() - common;
  return united == 0 ? 0.0 : static_cast<double>(common) / static_cast<double>(united);
}

double localisationIou(const ObjectTruth& truth, const std::optional<Eigen::Vector3d>& predicted) {
  if (!predicted || !predicted->allFinite() || truth.points.empty()) return 0;
  const double size = objectSize(truth.points);
  const Eigen::Vector3d error = *predicted - truth.reference;
  if (!(size > 0) || error.norm() / size >= kLocalisationLimit) return 0;
  return shiftedIou(truth.points, error);
}

double meanIou(const std::vector<ObjectTruth>& truths, const std::map<std::string, Eigen::Vector3d>& predicted) {
  if (truths.empty()) return 0;
  double sum = 0;
  for (const auto& t : truths) {
    std::optional<Eigen::Vector3d> p;
    const std::string want = plan::normalizedObjectName(t.name);
    for (const auto& [name, point] : predicted)
      if (plan::normalizedObjectName(name) == want) p = point;
    sum += localisationIou(t, p);
  }
  return sum / static_cast<double>(truths.size());
}

std::size_t lcsLength(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::size_t> previous(b.size() + 1, 0), current(b.size() + 1, 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t k = 1; k <= b.size(); ++k)
      current[k] = a[i - 1] == b[k - 1] ? previous[k - 1] + 1 : std::max(previous[k], current[k - 1]);
    std::swap(previous, current);
  }
  return previous[b.size()];
}

double rougeL(const std::vector<std::string>& predicted, const std::vector<std::string>& reference) {
  if (predicted.empty() && reference.empty()) return 1;
  return 2.0 * static_cast<double>(lcsLength(predicted, reference)) /
         static_cast<double>(predicted.size() + reference.size());
}

std::vector<std::string> stepTokens(const plan::Plan& p, const std::vector<NamedPlace>& places, double radius) {
  std::vector<std::string> tokens;
  for (const auto& step : p.steps) {
    if (!step.parse.ok()) {
      const auto paren = step.actionText.find('(');
      tokens.push_back("invalid:" + step.actionText.substr(0, std::min<std::size_t>(paren, 40)));
      continue;
    }
    const plan::Action& a = *step.parse.action;
    switch (a.kind) {
      case plan::ActionKind::MoveTo: {
        std::string name = "free";
        if (a.position) {
          double best = radius;
          for (const auto& place : places) {
            const double d = (place.point - *a.position).norm();
            if (d <= best) best = d, name = place.name;
          }
        } else if (!a.object.empty()) {
          name = plan::normalizedObjectName(a.object);
        }
        tokens.push_back("move_to:" + name);
        break;
      }
      case plan::ActionKind::Grasp: tokens.push_back("grasp"); break;
      case plan::ActionKind::Release: tokens.push_back("release"); break;
      case plan::ActionKind::Rotate: tokens.push_back("rotate"); break;
    }
  }
  return tokens;
}

double executability(const plan::Verification& v) { return v.steps.empty() ? 0.0 : v.executability; }

bool trialSucceeded(const plan::Verification& v) {
  if (v.steps.empty() || !v.taskSuccess) return false;
  return std::all_of(v.steps.begin(), v.steps.end(), [](const plan::StepReport& s) { return s.executable; });
}

}  // namespace gw::eval

// Readers of the .log and TUM trajectory formats, and TUM poses matched to frames by time.
#include "sensors/trajectory.h"
#include "core/numbers.h"

#include "core/files.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace gw::sensors {
namespace {

constexpr std::uint64_t kMaxTrajectoryBytes = 64ull << 20;
constexpr double kMaxPoseGapS = 0.02;  // a TUM pose farther in time from a frame is not its pose

// The numbers on one line; false when a token is not a finite number.
bool numbersOf(const std::string& line, std::vector<double>& out) {
  out.clear();
  std::istringstream in(line);
  std::string token;
  while (in >> token) {
    const auto d = parseDouble(token);
    if (!d) return false;
    out.push_back(*d);
  }
  return true;
}

}  // namespace

Result<std::vector<Eigen::Isometry3d>> loadTrajectoryLog(const std::string& path) {
  auto text = readFile(path, kMaxTrajectoryBytes);
  if (!text) return Error{text.error()};
  std::vector<std::string> lines;
  {
    std::istringstream in(*text);
    std::string line;
    while (std::getline(in, line))
      if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  if (lines.size() % 5 != 0)
    return makeError(path + ": truncated: " + std::to_string(lines.size()) +
                     " non-empty lines, expected 5 per pose ('i j k' then 4 rows of the 4x4)");
  std::vector<Eigen::Isometry3d> poses;
  std::vector<double> nums;
  for (size_t p = 0; p < lines.size() / 5; ++p) {
    const std::string where =
        path + ": pose " + std::to_string(p) + " (line " + std::to_string(5 * p + 1) + ")";
    if (!numbersOf(lines[5 * p], nums) || nums.size() != 3)
      return makeError(where + ": expected a header line of 3 frame ids");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      if (!numbersOf(lines[5 * p + 1 + size_t(r)], nums) || nums.size() != 4)
        return makeError(where + ": matrix row " + std::to_string(r) +
                         " must hold 4 finite numbers");
      for (int c = 0; c < 4; ++c) M(r, c) = nums[size_t(c)];
    }
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0 ||
        (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      return makeError(where +
                       ": not a rigid transform (rotation not orthonormal or last row "
                       "not 0 0 0 1)");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.matrix() = M;
    T.matrix().row(3) << 0, 0, 0, 1;
    poses.push_back(T);
  }
  if (poses.empty()) return makeError(path + ": no poses");
  return poses;
}

namespace {

// The non-empty, non-comment lines with their 1-based line numbers.
std::vector<std::pair<int, std::string>> contentLines(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && line[first] != '#') out.emplace_back(n, line);
  }
  return out;
}

// The frame's time when its file name is a number with a fraction (TUM's
// rgb/1305031102.175304.png); frame numbers such as Redwood's 00000.jpg are not times.
std::optional<double> timestampOf(const std::string& file) {
  const std::string stem = std::filesystem::path(file).stem().string();
  if (stem.find('.') == std::string::npos) return std::nullopt;
  return parseDouble(stem);
}

}  // namespace

Result<std::vector<TimedPose>> loadTumTrajectory(const std::string& path) {
  auto text = readFile(path, kMaxTrajectoryBytes);
  if (!text) return Error{text.error()};
  std::vector<TimedPose> poses;
  std::vector<double> n;
  for (const auto& [lineNo, line] : contentLines(*text)) {
    const std::string where = path + ": line " + std::to_string(lineNo);
    if (!numbersOf(line, n) || n.size() != 8)
      return makeError(where + ": expected 8 finite numbers 'timestamp tx ty tz qx qy qz qw'");
    const Eigen::Quaterniond q(n[7], n[4], n[5], n[6]);
    if (std::abs(q.norm() - 1) > 1e-2)
      return makeError(where + ": the quaternion (qx qy qz qw) is not of unit length (" + formatGeneral(q.norm()) + ")");
    TimedPose p;
    p.timestampS = n[0];
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(n[1], n[2], n[3]);
    poses.push_back(p);
  }
  if (poses.empty()) return makeError(path + ": no poses");
  return poses;
}

Result<std::vector<Eigen::Isometry3d>> loadTrajectory(const std::string& path,
                                                      const std::vector<std::string>& frameFiles) {
  auto text = readFile(path, kMaxTrajectoryBytes);
  if (!text) return Error{text.error()};
  const auto lines = contentLines(*text);
  std::vector<double> first;
  if (lines.empty() || !numbersOf(lines.front().second, first) || first.size() != 8) return loadTrajectoryLog(path);
  auto timed = loadTumTrajectory(path);
  if (!timed) return Error{timed.error()};
  std::vector<Eigen::Isometry3d> poses;
  const bool byTime = !frameFiles.empty() && std::all_of(frameFiles.begin(), frameFiles.end(),
                                                         [](const std::string& f) { return timestampOf(f).has_value(); });
  if (!byTime) {
    for (const auto& p : *timed) poses.push_back(p.pose);
    return poses;
  }
  for (const auto& file : frameFiles) {
    const double t = *timestampOf(file);
    const auto nearest = std::min_element(timed->begin(), timed->end(), [t](const TimedPose& a, const TimedPose& b) {
      return std::abs(a.timestampS - t) < std::abs(b.timestampS - t);
    });
    if (std::abs(nearest->timestampS - t) > kMaxPoseGapS)
      return makeError(path + ": no pose within " + formatGeneral(kMaxPoseGapS * 1000) + " ms of frame " + file +
                       " (nearest at " + formatFixed(nearest->timestampS, 6) + ")");
    poses.push_back(nearest->pose);
  }
  return poses;
}

}  // namespace gw::sensors

#include "sensors/trajectory.h"
#include "core/numbers.h"

#include "core/files.h"

#include <cmath>
#include <sstream>

namespace gw {
namespace {

constexpr std::uint64_t kMaxTrajectoryBytes = 64ull << 20;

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

}  // namespace gw

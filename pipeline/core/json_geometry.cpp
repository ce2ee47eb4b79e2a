#include "core/json_geometry.h"

#include <cmath>
#include <vector>

namespace gw {

double roundTo(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

nlohmann::json toJson(const Eigen::Vector3d& v, int decimals) {
  return nlohmann::json::array({roundTo(v.x(), decimals), roundTo(v.y(), decimals),
                                roundTo(v.z(), decimals)});
}

nlohmann::json toJson(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(row);
  }
  return rows;
}

Result<Eigen::Isometry3d> transformFromJson(const nlohmann::json& j, const std::string& what) {
  std::vector<double> flat;
  auto take = [&](const nlohmann::json& x) {
    if (!x.is_number()) return false;
    const double d = x.get<double>();
    if (!std::isfinite(d)) return false;
    flat.push_back(d);
    return true;
  };
  if (!j.is_array()) return makeError(what + ": expected a 4x4 matrix (array of 4 rows)");
  for (const auto& e : j) {
    if (e.is_array()) {
      if (e.size() != 4) return makeError(what + ": every row must have 4 numbers");
      for (const auto& x : e)
        if (!take(x)) return makeError(what + ": matrix entries must be finite numbers");
    } else if (!take(e)) {
      return makeError(what + ": matrix entries must be finite numbers");
    }
  }
  if (flat.size() == 12) flat.insert(flat.end(), {0, 0, 0, 1});
  if (flat.size() != 16) return makeError(what + ": expected 16 numbers (4x4), got " +
                                          std::to_string(flat.size()));
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = flat[static_cast<size_t>(i)];
  const Eigen::Matrix3d R = M.block<3, 3>(0, 0);
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
    return makeError(what + ": the rotation part is not a rotation matrix");
  if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    return makeError(what + ": the last row must be 0 0 0 1");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = M;
  return T;
}

Result<Eigen::Vector3d> vector3FromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) return makeError(what + ": expected [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<size_t>(i)].is_number()) return makeError(what + ": expected numbers");
    v[i] = j[static_cast<size_t>(i)].get<double>();
    if (!std::isfinite(v[i])) return makeError(what + ": values must be finite");
  }
  return v;
}

}  // namespace gw

#include "plan/format.h"
#include "core/numbers.h"

#include <cmath>

namespace gw::plan {

std::string formatNumber(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  return gw::formatFixed(v, decimals);  // C locale, no "-0.00"
}

std::string formatPoint(const Eigen::Vector3d& p, int decimals) {
  return "[" + formatNumber(p.x(), decimals) + ", " + formatNumber(p.y(), decimals) + ", " +
         formatNumber(p.z(), decimals) + "]";
}

}  // namespace gw::plan

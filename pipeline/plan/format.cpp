#include "plan/format.h"

#include <cmath>
#include <cstdio>

namespace gw::plan {

std::string formatNumber(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s == "-0.00" || s == "-0.0" || s == "-0") s.erase(0, 1);
  return s;
}

std::string formatPoint(const Eigen::Vector3d& p, int decimals) {
  return "[" + formatNumber(p.x(), decimals) + ", " + formatNumber(p.y(), decimals) + ", " +
         formatNumber(p.z(), decimals) + "]";
}

}  // namespace gw::plan

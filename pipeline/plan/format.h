// Number and point formatting for the verifier's messages: metres with two decimals, "[x, y, z]".
#pragma once

#include <Eigen/Core>

#include <string>

namespace gw::plan {

std::string formatNumber(double v, int decimals = 2);
std::string formatPoint(const Eigen::Vector3d& p, int decimals = 2);

}  // namespace gw::plan

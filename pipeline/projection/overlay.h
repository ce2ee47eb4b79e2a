// Pictures and tables of a projection result: scan points drawn over the camera image coloured by
// depth, and the CSV listing of every projected point (what `groundwork register` writes).
#pragma once

#include "projection/projection.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::projection {

// A copy of `bgr` with one small filled circle per point, coloured by depth with the turbo colour
// map (near = blue, far = red, over the 2nd..98th depth percentile), far points drawn first.
cv::Mat drawDepthOverlay(const cv::Mat& bgr, const std::vector<ProjectedPoint>& points,
                         int radiusPx = 2);

// "index,u,v,depth\n" then one line per point, u and v with 3 decimals, depth with 4.
std::string projectedPointsCsv(const std::vector<ProjectedPoint>& points);

}  // namespace gw::projection

// The objects' 3D centroids from their masks, which `bench perceive` compares between Groundwork
// and the peers; beside the timing helpers, since groundwork reports its own without the peers.
#include "bench/peer.h"

#include <algorithm>

namespace gw::bench {

std::vector<Eigen::Vector3d> maskCentroids3d(const Frame& frame, const segmentation::Segmentation& segmentation) {
  std::vector<Eigen::Vector3d> sum(segmentation.objects.size(), Eigen::Vector3d::Zero());
  std::vector<double> n(segmentation.objects.size(), 0);
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u) {
      const int k = segmentation.labels.at<int>(v, u);
      if (k <= 0 || static_cast<size_t>(k) > sum.size() || !frame.hasPoint(u, v)) continue;
      sum[static_cast<size_t>(k - 1)] += frame.pointCamera(u, v);
      n[static_cast<size_t>(k - 1)] += 1;
    }
  for (size_t k = 0; k < sum.size(); ++k) sum[k] /= std::max(1.0, n[k]);
  return sum;
}

}  // namespace gw::bench

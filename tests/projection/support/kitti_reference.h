// The test's own reading of the KITTI frame, independent of pipeline/sensors: calib.txt parsed
// here and the .bin read as raw floats, so the projection can be checked against P2 R0 Tr.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace gw::test {

struct KittiReference {
  Eigen::Matrix<double, 3, 4> P;  // P2 * R0_rect * Tr_velo_to_cam
  std::vector<Eigen::Vector4f> points;
};

// Loads GW_DATA_DIR/kitti/000008; aborts the test run on failure (the data must be there).
KittiReference loadKittiReference();

}  // namespace gw::test

#include "support/kitti_reference.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace gw::test {
namespace {

std::vector<double> numbers(const std::map<std::string, std::string>& lines, const char* key) {
  std::vector<double> v;
  std::istringstream in(lines.at(key));
  double d;
  while (in >> d) v.push_back(d);
  return v;
}

}  // namespace

KittiReference loadKittiReference() {
  const std::string dir = std::string(GW_DATA_DIR) + "/kitti/000008/";
  std::ifstream calib(dir + "calib.txt");
  std::map<std::string, std::string> lines;
  std::string line;
  while (std::getline(calib, line)) {
    const auto colon = line.find(':');
    if (colon != std::string::npos) lines[line.substr(0, colon)] = line.substr(colon + 1);
  }
  const auto p2 = numbers(lines, "P2"), r0 = numbers(lines, "R0_rect"),
             tr = numbers(lines, "Tr_velo_to_cam");
  if (p2.size() != 12 || r0.size() != 9 || tr.size() != 12) {
    std::fprintf(stderr, "kitti_reference: cannot parse %scalib.txt\n", dir.c_str());
    std::abort();
  }
  Eigen::Matrix<double, 3, 4> P2;
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      P2(r, c) = p2[size_t(4 * r + c)];
      Tr(r, c) = tr[size_t(4 * r + c)];
      if (c < 3) R0(r, c) = r0[size_t(3 * r + c)];
    }
  KittiReference ref;
  ref.P = P2 * R0 * Tr;
  std::ifstream bin(dir + "velodyne.bin", std::ios::binary);
  float rec[4];
  while (bin.read(reinterpret_cast<char*>(rec), sizeof rec))
    ref.points.emplace_back(rec[0], rec[1], rec[2], rec[3]);
  return ref;
}

}  // namespace gw::test

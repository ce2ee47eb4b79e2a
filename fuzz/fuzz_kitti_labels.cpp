// KITTI object labels (label_2.txt: type, truncation, occlusion, alpha, 2D box, 3D size, location,
// rotation) through the KITTI label segmenter on a frame of half KITTI's image size (boxes reach past
// its edges as well as into it; the smaller label image keeps the target fast). The segmenter
// takes a path: the bytes go to a file in /dev/shm.
#include "fuzz_support.h"
#include "segmentation/segmentation.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("label_2.txt");
  static const gw::Frame frame = [] {
    gw::Frame f;
    f.bgr = cv::Mat(188, 621, CV_8UC3, cv::Scalar(0, 0, 0));
    f.xyz = cv::Mat(188, 621, CV_32FC3, cv::Scalar(0, 0, 10));
    f.K = {360.8, 360.8, 304.8, 86.5, 621, 188};
    return f;
  }();
  gw::fuzz::writeFile(path, data, size);
  (void)gw::segmentation::KittiLabelSegmenter(path).segment(frame);
  return 0;
}

// libgw_image_codecs.so: OpenCV's imgcodecs behind the function table core/image_codecs.h loads.
#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

namespace {

cv::Mat readFile(const std::string& path, int flags) { return cv::imread(path, flags); }
bool writeFile(const std::string& path, cv::InputArray image, const std::vector<int>& params) {
  return cv::imwrite(path, image, params);
}
cv::Mat decode(cv::InputArray bytes, int flags) { return cv::imdecode(bytes, flags); }
bool encode(const std::string& ext, cv::InputArray image, std::vector<uchar>& bytes, const std::vector<int>& params) {
  return cv::imencode(ext, image, bytes, params);
}

const gw::image::Codecs kCodecs = {gw::image::kCodecsVersion, readFile, writeFile, decode, encode};

}  // namespace

extern "C" __attribute__((visibility("default"))) const gw::image::Codecs* gw_image_codecs() { return &kCodecs; }

// Image files through OpenCV's imgcodecs, loaded on first use (docs/install.md, "Start-up"):
// Debian builds libopencv_imgcodecs with GDAL, GDCM, OpenEXR, libheif and more, 139 shared
// libraries that every command would load at start; here they are loaded by the first command
// that reads or writes an image png_codec.h does not handle (PNG files of the common forms are
// read and written there, over zlib), from the module libgw_image_codecs.so
// (image_codecs_module.cpp): P/lib/groundwork/ of an installed tree, else the build folder's.
// Same signatures and results as cv::imread, cv::imwrite, cv::imdecode and cv::imencode (the
// IMREAD_ and IMWRITE_ flags of opencv2/imgcodecs.hpp); when the module cannot be loaded, reads
// give an empty image and writes false, after one message on stderr naming where it was looked for.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::image {

cv::Mat imread(const std::string& path, int flags);
bool imwrite(const std::string& path, cv::InputArray image, const std::vector<int>& params = {});
cv::Mat imdecode(cv::InputArray bytes, int flags);
bool imencode(const std::string& ext, cv::InputArray image, std::vector<uchar>& bytes,
              const std::vector<int>& params = {});

// The module's function table (image_codecs_module.cpp fills it).
struct Codecs {
  int version;
  cv::Mat (*imread)(const std::string&, int);
  bool (*imwrite)(const std::string&, cv::InputArray, const std::vector<int>&);
  cv::Mat (*imdecode)(cv::InputArray, int);
  bool (*imencode)(const std::string&, cv::InputArray, std::vector<uchar>&, const std::vector<int>&);
};
constexpr int kCodecsVersion = 1;

}  // namespace gw::image

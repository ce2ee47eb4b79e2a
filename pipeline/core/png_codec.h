// PNG files read and written here through libpng, without OpenCV's imgcodecs (docs/install.md,
// "Start-up"): loading imgcodecs brings Debian's GDAL, GDCM, OpenEXR, libheif ... chain, 139
// shared libraries and about 150 ms, into a process that writes one PNG. image_codecs.cpp tries
// these first and loads the imgcodecs module only for what they decline.
//
// The same libpng calls as OpenCV's PNG codec, so the results are OpenCV's: read, every PNG form
// (grey, grey+alpha, RGB, RGBA, palette, transparency, 1 to 16 bits, interlaced) for
// IMREAD_UNCHANGED and any mix of IMREAD_COLOR, IMREAD_ANYDEPTH and IMREAD_ANYCOLOR (grey when
// none); written, 8-bit and 16-bit images of 1, 3 or 4 channels (grey, BGR, BGRA) with OpenCV's
// defaults (Sub filter, zlib level 1, run-length strategy) or the IMWRITE_PNG_COMPRESSION and
// IMWRITE_PNG_STRATEGY given. Declined (std::nullopt, the caller hands them to imgcodecs): files
// with an eXIf chunk (imread turns the image by its orientation), other flags (reduced sizes),
// bilevel writing and other parameters, other image types. A broken file of a PNG signature
// (bad CRC, truncated data, a bad filter byte, sizes past imread's limits) gives an empty cv::Mat,
// as cv::imdecode does; libpng's messages are not printed.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gw::image::png {

// True when `bytes` start with the PNG signature.
bool isPng(const unsigned char* bytes, std::size_t size);

// The decoded image, an empty Mat for a broken file of a supported form, nullopt when declined.
std::optional<cv::Mat> decode(const unsigned char* bytes, std::size_t size, int flags);

// The encoded file, or nullopt when declined (the image's type or a parameter is not handled here).
std::optional<std::vector<uchar>> encode(const cv::Mat& image, const std::vector<int>& params);

}  // namespace gw::image::png

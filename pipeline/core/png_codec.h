// PNG files read and written here over zlib, without OpenCV's imgcodecs (docs/install.md,
// "Start-up"): loading imgcodecs brings Debian's GDAL, GDCM, OpenEXR, libheif ... chain, 139
// shared libraries and about 150 ms, into a process that writes one PNG. image_codecs.cpp tries
// these first and loads the imgcodecs module only for what they decline.
//
// Written: 8-bit and 16-bit images of 1, 3 or 4 channels (grey, BGR, BGRA as OpenCV's imwrite
// takes them), non-interlaced, with OpenCV's choices: by default the Sub filter, zlib level 1 and
// the run-length strategy; with IMWRITE_PNG_COMPRESSION given, that level, the default strategy and
// a filter chosen per row. Read: non-interlaced grey, grey+alpha, RGB and RGBA files of 8 or 16
// bits, as cv::imread gives them for IMREAD_UNCHANGED, IMREAD_COLOR (8-bit BGR) and
// IMREAD_GRAYSCALE (of a grey file) and IMREAD_ANYDEPTH (of a grey file). Anything else (palette,
// interlaced, fewer than 8 bits, other flags or parameters) is declined: std::nullopt, and the
// caller hands it to imgcodecs. A PNG that is declared in a supported form but is broken
// (bad CRC, truncated data, a bad filter byte) gives an empty cv::Mat, as cv::imdecode does.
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

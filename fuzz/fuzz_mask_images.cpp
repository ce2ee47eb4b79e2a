// Mask images: a label PNG (8- or 16-bit, 0 = background, k = object k) through the mask-file
// segmenter on a frame of its size, and the same PNG as the one object of a mask folder
// (readMaskFolder, and the segmenter on the folder). The segmenter and the folder reader take
// paths: the bytes go to files in /dev/shm. The first byte picks the frame's size.
#include "fuzz_support.h"
#include "segmentation/mask_formats.h"
#include "segmentation/segmentation.h"

#include <filesystem>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string labels = gw::fuzz::scratchPath("labels.png");
  static const std::string folder = [] {
    const std::string dir = gw::fuzz::scratchPath("masks");
    std::filesystem::create_directories(dir);
    return dir;
  }();
  static const std::string object = folder + "/mug.png";
  gw::fuzz::Bytes in(data, size);
  static const int sizes[][2] = {{64, 48}, {32, 32}, {1, 1}, {640, 480}};
  static const std::vector<gw::Frame> frames = [] {
    std::vector<gw::Frame> all;
    for (const auto& wh : sizes) {
      gw::Frame frame;
      frame.bgr = cv::Mat(wh[1], wh[0], CV_8UC3, cv::Scalar(0, 0, 0));
      frame.xyz = cv::Mat(wh[1], wh[0], CV_32FC3, cv::Scalar(0, 0, 1));
      frame.K = {500, 500, wh[0] / 2.0, wh[1] / 2.0, wh[0], wh[1]};
      all.push_back(frame);
    }
    return all;
  }();
  const int pick = in.byte() % 4;
  const auto& wh = sizes[pick];
  const gw::Frame& frame = frames[pick];
  const std::string bytes = in.rest();
  gw::fuzz::writeText(labels, bytes);
  gw::fuzz::writeText(object, bytes);
  (void)gw::segmentation::MaskFileSegmenter(labels, {}).segment(frame);
  (void)gw::segmentation::MaskFileSegmenter(folder, {}).segment(frame);
  (void)gw::segmentation::readMaskFolder(folder, wh[0], wh[1]);
  (void)gw::segmentation::readMaskImage(labels, true);
  return 0;
}

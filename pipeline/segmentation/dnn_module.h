// The network module, libgw_dnn.so (dnn_module.cpp), loaded by the first ONNX segmenter opened
// (onnx_segmenter.cpp, core/modules.h): OpenCV's dnn brings libprotobuf with it, which a command
// that segments no image with a network should not load. This table is what the segmenter needs
// of cv::dnn. No exception crosses it: a failure is a code and OpenCV's text.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace gw::segmentation {

enum class DnnFailure { None, OpenCv, Other, Empty };  // OpenCv: `error` is cv::Exception's err

struct DnnModule {
  int version;
  // The network of an ONNX file's bytes, on OpenCV's own CPU backend, and its output names.
  void* (*load)(const std::string& bytes, std::vector<std::string>& outputNames, DnnFailure& failure,
                std::string& error);
  void (*release)(void* net);
  // The first output shape of each unconnected output layer for a [1, 3, height, width] input.
  DnnFailure (*outputShapes)(void* net, int height, int width, std::vector<std::vector<int>>& shapes,
                             std::string& error);
  // Runs the network on a BGR image of the input's size (scaled to 0..1, RGB).
  DnnFailure (*forward)(void* net, const cv::Mat& bgr, const std::vector<std::string>& outputNames,
                        std::vector<cv::Mat>& outs, std::string& error);
  // cv::dnn::NMSBoxes.
  void (*nms)(const std::vector<cv::Rect2d>& boxes, const std::vector<float>& scores, float scoreThreshold,
              float nmsThreshold, std::vector<int>& kept, float eta, int topK);
};
constexpr int kDnnModuleVersion = 1;

}  // namespace gw::segmentation

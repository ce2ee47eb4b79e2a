// libgw_dnn.so: OpenCV's dnn behind the table of dnn_module.h.
#include "segmentation/dnn_module.h"

#include <opencv2/dnn.hpp>

#include <exception>

namespace {

using gw::segmentation::DnnFailure;

void* load(const std::string& bytes, std::vector<std::string>& outputNames, DnnFailure& failure, std::string& error) {
  try {
    auto net = std::make_unique<cv::dnn::Net>(cv::dnn::readNetFromONNX(bytes.data(), bytes.size()));
    if (net->empty()) {
      failure = DnnFailure::Empty;
      return nullptr;
    }
    net->setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net->setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    outputNames = net->getUnconnectedOutLayersNames();
    failure = DnnFailure::None;
    return net.release();
  } catch (const cv::Exception& e) {
    failure = DnnFailure::OpenCv;
    error = e.err;
  } catch (const std::exception& e) {
    failure = DnnFailure::Other;
    error = e.what();
  }
  return nullptr;
}

void release(void* net) { delete static_cast<cv::dnn::Net*>(net); }

DnnFailure outputShapes(void* net, int height, int width, std::vector<std::vector<int>>& shapes, std::string& error) {
  auto& n = *static_cast<cv::dnn::Net*>(net);
  try {
    for (int id : n.getUnconnectedOutLayers()) {
      std::vector<cv::dnn::MatShape> in, out;
      n.getLayerShapes(cv::dnn::MatShape{1, 3, height, width}, id, in, out);
      shapes.push_back(out.empty() ? std::vector<int>{} : std::vector<int>(out[0].begin(), out[0].end()));
    }
    return DnnFailure::None;
  } catch (const cv::Exception& e) {
    error = e.err;
    return DnnFailure::OpenCv;
  } catch (const std::exception& e) {
    error = e.what();
    return DnnFailure::Other;
  }
}

DnnFailure forward(void* net, const cv::Mat& bgr, const std::vector<std::string>& outputNames, std::vector<cv::Mat>& outs,
                   std::string& error) {
  auto& n = *static_cast<cv::dnn::Net*>(net);
  try {
    n.setInput(cv::dnn::blobFromImage(bgr, 1.0 / 255, cv::Size(), cv::Scalar(), /*swapRB=*/true, false));
    n.forward(outs, outputNames);
    return DnnFailure::None;
  } catch (const cv::Exception& e) {
    error = e.err;
    return DnnFailure::OpenCv;
  } catch (const std::exception& e) {
    error = e.what();
    return DnnFailure::Other;
  }
}

void nms(const std::vector<cv::Rect2d>& boxes, const std::vector<float>& scores, float scoreThreshold, float nmsThreshold,
         std::vector<int>& kept, float eta, int topK) {
  cv::dnn::NMSBoxes(boxes, scores, scoreThreshold, nmsThreshold, kept, eta, topK);
}

const gw::segmentation::DnnModule kModule = {gw::segmentation::kDnnModuleVersion, load, release, outputShapes, forward, nms};

}  // namespace

extern "C" __attribute__((visibility("default"))) const void* gw_dnn_module() { return &kModule; }

// An instance-segmentation network the user brings, run through OpenCV's DNN module (loaded with
// the first network opened, dnn_module.h): the segmenter behind
// `--segmenter onnx:MODEL.onnx[:CLASSES.txt]`.
//
// The network must have YOLOv8-seg's exported layout (ultralytics `yolo export format=onnx`):
//   input   [1, 3, H, W]          RGB, 0..1, the frame letterboxed to W x H (grey 114 borders);
//   output0 [1, 4 + nc + nm, N]   per candidate: cx, cy, w, h (input pixels), nc class scores,
//                                 nm mask coefficients;
//   output1 [1, nm, mh, mw]       mask prototypes.
// A candidate's mask is sigmoid(coefficients . prototypes) > 0.5, cropped to its box and scaled
// back to the frame. A network whose outputs differ is refused when it is opened, with the layout
// expected and the one it has.
#pragma once

#include "core/result.h"
#include "segmentation/segmentation.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gw::segmentation {

struct OnnxSegmenterParams {
  float confidenceThreshold = 0.25f;  // a candidate's best class score must reach this
  float nmsIou = 0.45f;               // same-class boxes overlapping more than this: the best stays
  float maskThreshold = 0.5f;         // on sigmoid(coefficients . prototypes)
  int maxObjects = 100;
};

// What follows "onnx:" in --segmenter: MODEL.onnx, optionally ":CLASSES.txt" (one name a line).
struct OnnxModelSpec {
  std::string modelPath;
  std::string classesPath;  // "" = classes are named class_0, class_1, ...
};
Result<OnnxModelSpec> parseOnnxSpec(const std::string& text);

// One object the network found, in frame pixels.
struct NetworkInstance {
  int classId = 0;
  std::string className;
  float score = 0;
  cv::Rect box;  // clipped to the frame
  cv::Mat mask;  // CV_8U, box size, 255 = the object's pixel
};

struct DnnModule;  // dnn_module.h

class OnnxSegmenter : public Segmenter {
 public:
  // Loads the network and the class names and checks the network's layout. An object whose
  // name ("cup_2") or class ("cup") is a name in `naming` takes its `fragile` flag (a scene
  // file's objects); labels play no part, the network numbers its own objects.
  static Result<std::unique_ptr<OnnxSegmenter>> open(const OnnxModelSpec& spec, ObjectNaming naming = {},
                                                     OnnxSegmenterParams params = {});

  std::string name() const override { return "onnx"; }
  // Objects numbered left to right by their box centre, named by class ("cup"; "cup_1",
  // "cup_2" when a class is found more than once); where masks overlap, the higher score wins.
  Result<Segmentation> segment(const Frame& frame) override;

  // The network's instances on a BGR image, after the confidence threshold and NMS, best first.
  Result<std::vector<NetworkInstance>> detect(const cv::Mat& bgr);

  cv::Size inputSize() const { return inputSize_; }
  int classCount() const { return classCount_; }
  const std::vector<std::string>& classNames() const { return classNames_; }

 private:
  OnnxSegmenter() = default;

  std::string modelPath_;
  OnnxSegmenterParams params_;
  ObjectNaming naming_;
  const DnnModule* dnn_ = nullptr;
  std::shared_ptr<void> net_;  // the module's network
  std::vector<std::string> outputNames_;
  cv::Size inputSize_;
  int classCount_ = 0;  // nc, known once the layout is checked
  std::vector<std::string> classNames_;
};

}  // namespace gw::segmentation

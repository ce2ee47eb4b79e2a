// The YOLOv8-seg network segmenter (see the header): letterbox, forward, threshold, NMS, masks.
#include "segmentation/onnx_segmenter.h"

#include "segmentation/dnn_module.h"

#include "core/files.h"
#include "core/modules.h"
#include "core/numbers.h"

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <map>
#include <optional>
#include <sstream>

namespace gw::segmentation {

namespace {

constexpr std::uint64_t kMaxModelBytes = 2ull * 1024 * 1024 * 1024;
constexpr int kDefaultInputSide = 640;  // ultralytics' export size, for a model with dynamic input
constexpr int kMaxInputSide = 8192;

std::string shapeText(const std::vector<int>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::vector<int> shapeOf(const cv::Mat& m) { return std::vector<int>(m.size.p, m.size.p + m.dims); }

// The input's declared [1, 3, H, W], read from the ONNX file itself (OpenCV's importer does not
// say): a minimal walk over the protobuf wire format of ModelProto.graph.input, skipping inputs
// that are initializers. Dimensions that are symbolic (dynamic) are 0.
class ProtoReader {
 public:
  ProtoReader(const char* begin, const char* end) : p_(begin), end_(end) {}
  bool done() const { return p_ >= end_; }
  bool ok() const { return ok_; }

  // The next field's number and wire type; false at the end or on bad bytes.
  bool next(int& field, int& wireType) {
    std::uint64_t key = 0;
    if (done() || !varint(key)) return false;
    field = int(key >> 3);
    wireType = int(key & 7);
    return true;
  }
  bool varint(std::uint64_t& v) {
    v = 0;
    for (int shift = 0; shift < 64 && p_ < end_; shift += 7) {
      const auto byte = static_cast<unsigned char>(*p_++);
      v |= std::uint64_t(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return true;
    }
    return ok_ = false;
  }
  bool bytes(ProtoReader& inner) {
    std::uint64_t n = 0;
    if (!varint(n) || n > std::uint64_t(end_ - p_)) return ok_ = false;
    inner = ProtoReader(p_, p_ + n);
    p_ += n;
    return true;
  }
  std::string string() {
    ProtoReader inner(nullptr, nullptr);
    if (!bytes(inner)) return {};
    return std::string(inner.p_, inner.end_);
  }
  bool skip(int wireType) {
    std::uint64_t v = 0;
    ProtoReader inner(nullptr, nullptr);
    switch (wireType) {
      case 0: return varint(v);
      case 1: return advance(8);
      case 2: return bytes(inner);
      case 5: return advance(4);
      default: return ok_ = false;
    }
  }

 private:
  bool advance(std::ptrdiff_t n) {
    if (end_ - p_ < n) return ok_ = false;
    p_ += n;
    return true;
  }
  const char* p_;
  const char* end_;
  bool ok_ = true;
};

struct DeclaredInput {
  std::string name;
  std::vector<long long> dims;  // 0 = dynamic
};

// ValueInfoProto: 1 name, 2 type -> TypeProto: 1 tensor_type -> 2 shape -> 1 dim -> 1 dim_value.
DeclaredInput readValueInfo(ProtoReader r) {
  DeclaredInput in;
  int field = 0, wire = 0;
  while (r.next(field, wire)) {
    if (field == 1 && wire == 2) {
      in.name = r.string();
    } else if (field == 2 && wire == 2) {
      ProtoReader type(nullptr, nullptr);
      r.bytes(type);
      while (type.next(field, wire)) {
        if (field != 1 || wire != 2) { type.skip(wire); continue; }
        ProtoReader tensor(nullptr, nullptr);
        type.bytes(tensor);
        while (tensor.next(field, wire)) {
          if (field != 2 || wire != 2) { tensor.skip(wire); continue; }
          ProtoReader shape(nullptr, nullptr);
          tensor.bytes(shape);
          while (shape.next(field, wire)) {
            if (field != 1 || wire != 2) { shape.skip(wire); continue; }
            ProtoReader dim(nullptr, nullptr);
            shape.bytes(dim);
            long long value = 0;
            while (dim.next(field, wire)) {
              std::uint64_t v = 0;
              if (field == 1 && wire == 0 && dim.varint(v)) value = static_cast<long long>(v);
              else dim.skip(wire);
            }
            in.dims.push_back(value);
          }
        }
      }
    } else if (!r.skip(wire)) {
      break;
    }
  }
  return in;
}

// The graph's first input that is not an initializer.
std::optional<DeclaredInput> declaredInput(const std::string& model) {
  ProtoReader file(model.data(), model.data() + model.size());
  int field = 0, wire = 0;
  while (file.next(field, wire)) {
    if (field != 7 || wire != 2) {  // ModelProto.graph
      if (!file.skip(wire)) return std::nullopt;
      continue;
    }
    ProtoReader graph(nullptr, nullptr);
    if (!file.bytes(graph)) return std::nullopt;
    std::vector<std::string> initializers;
    std::vector<DeclaredInput> inputs;
    while (graph.next(field, wire)) {
      if (field == 5 && wire == 2) {  // GraphProto.initializer: TensorProto, name = 8
        ProtoReader tensor(nullptr, nullptr);
        graph.bytes(tensor);
        int f = 0, w = 0;
        while (tensor.next(f, w)) {
          if (f == 8 && w == 2) initializers.push_back(tensor.string());
          else if (!tensor.skip(w)) break;
        }
      } else if (field == 11 && wire == 2) {  // GraphProto.input
        ProtoReader info(nullptr, nullptr);
        graph.bytes(info);
        inputs.push_back(readValueInfo(info));
      } else if (!graph.skip(wire)) {
        return std::nullopt;
      }
    }
    for (const auto& in : inputs)
      if (std::find(initializers.begin(), initializers.end(), in.name) == initializers.end()) return in;
    return std::nullopt;
  }
  return std::nullopt;
}

std::string trimmed(std::string s) {
  const auto notSpace = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), notSpace));
  s.erase(std::find_if(s.rbegin(), s.rend(), notSpace).base(), s.end());
  return s;
}

// An OpenCV exception's text on one line: its nested messages start lines with "> ".
std::string oneLine(const std::string& text) {
  std::string out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = trimmed(line);
    while (line.rfind(">", 0) == 0) line = trimmed(line.substr(1));
    if (!line.empty()) out += (out.empty() ? "" : " ") + line;
  }
  return out;
}

Result<std::vector<std::string>> readClassNames(const std::string& path) {
  auto text = readFile(path, 16ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  std::vector<std::string> names;
  std::istringstream lines(*text);
  std::string line;
  while (std::getline(lines, line)) {
    line = trimmed(line);
    if (!line.empty()) names.push_back(line);
  }
  if (names.empty()) return makeError(path + ": no class names in it (expected one name a line)");
  return names;
}

const char* kExpectedLayout =
    "expected YOLOv8-seg's layout: input [1, 3, H, W]; output0 [1, 4+nc+nm, N] (cx, cy, w, h, nc class "
    "scores, nm mask coefficients per candidate) and output1 [1, nm, mh, mw] (mask prototypes)";

// Which of the outputs are the candidates and the prototypes, and nc; or why they do not fit.
struct Layout {
  int candidates = -1, prototypes = -1;
  int nc = 0, nm = 0;
};
Result<Layout> checkLayout(const std::vector<std::vector<int>>& shapes, const std::vector<std::string>& names) {
  std::string got;
  for (size_t i = 0; i < shapes.size(); ++i)
    got += std::string(i ? ", " : "") + (i < names.size() ? names[i] + " " : "") + shapeText(shapes[i]);
  const auto refuse = [&](const std::string& why) {
    return makeError(std::string("not a YOLOv8-seg network (") + why + "): " + kExpectedLayout + "; it has " +
                     std::to_string(shapes.size()) + (shapes.size() == 1 ? " output: " : " outputs: ") + got);
  };
  if (shapes.size() != 2) return refuse("it needs two outputs");
  Layout l;
  for (int i = 0; i < 2; ++i) {
    if (shapes[i].size() == 3) l.candidates = i;
    if (shapes[i].size() == 4) l.prototypes = i;
  }
  if (l.candidates < 0 || l.prototypes < 0) return refuse("one 3-dimensional and one 4-dimensional output");
  const auto& c = shapes[l.candidates];
  const auto& p = shapes[l.prototypes];
  if (c[0] != 1 || p[0] != 1) return refuse("batch 1");
  l.nm = p[1];
  l.nc = c[1] - 4 - l.nm;
  if (l.nm < 1 || p[2] < 1 || p[3] < 1 || c[2] < 1) return refuse("empty dimensions");
  if (l.nc < 1) return refuse(std::to_string(c[1]) + " values per candidate leave no class scores beside 4 box values and " +
                              std::to_string(l.nm) + " mask coefficients");
  return l;
}

}  // namespace

Result<OnnxModelSpec> parseOnnxSpec(const std::string& text) {
  OnnxModelSpec spec;
  const auto colon = text.rfind(':');
  spec.modelPath = colon == std::string::npos ? text : text.substr(0, colon);
  if (colon != std::string::npos) spec.classesPath = text.substr(colon + 1);
  if (spec.modelPath.empty() || (colon != std::string::npos && spec.classesPath.empty()))
    return makeError("onnx segmenter: expected onnx:MODEL.onnx or onnx:MODEL.onnx:CLASSES.txt, got 'onnx:" + text + "'");
  return spec;
}

Result<std::unique_ptr<OnnxSegmenter>> OnnxSegmenter::open(const OnnxModelSpec& spec, ObjectNaming naming,
                                                          OnnxSegmenterParams params) {
  auto bytes = readFile(spec.modelPath, kMaxModelBytes);
  if (!bytes) return makeError("onnx segmenter: " + bytes.error());
  std::unique_ptr<OnnxSegmenter> s(new OnnxSegmenter);
  s->modelPath_ = spec.modelPath;
  s->params_ = params;
  s->naming_ = std::move(naming);
  // The importer's failure comes back as the error; its own log line on stderr would say it twice.
  const auto logLevel = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  struct RestoreLog {
    cv::utils::logging::LogLevel level;
    ~RestoreLog() { cv::utils::logging::setLogLevel(level); }
  } restore{logLevel};
  static std::string loadError;
  static const DnnModule* module = static_cast<const DnnModule*>(
      modules::load("libgw_dnn.so", GW_DNN_MODULE, "gw_dnn_module", kDnnModuleVersion, loadError));
  if (!module) return makeError(spec.modelPath + ": cannot run ONNX networks: " + loadError);
  s->dnn_ = module;
  DnnFailure failure = DnnFailure::None;
  std::string error;
  void* net = module->load(*bytes, s->outputNames_, failure, error);
  if (failure == DnnFailure::OpenCv) {
    // OpenCV 4.6 cannot add two constants of different shapes (parseBias) nor take some Reshape
    // masks; an unsimplified YOLOv8 export has both in its head, which constant folding removes.
    const bool exportProblem = error.find("parseBias") != std::string::npos ||
                               error.find("computeShapeByReshapeMask") != std::string::npos;
    return makeError(spec.modelPath + ": OpenCV " CV_VERSION "'s ONNX importer cannot load it: " + oneLine(error) +
                     (exportProblem ? " (a YOLOv8 model: export it again with opset=12 simplify=True, which folds "
                                      "the constants this importer cannot handle)"
                                    : ""));
  }
  if (failure == DnnFailure::Other) return makeError(spec.modelPath + ": OpenCV's ONNX importer cannot load it: " + error);
  if (!net) return makeError(spec.modelPath + ": OpenCV's ONNX importer loaded no network");
  s->net_ = std::shared_ptr<void>(net, module->release);

  const auto input = declaredInput(*bytes);
  if (!input) return makeError(spec.modelPath + ": the ONNX graph declares no input");
  if (input->dims.size() != 4 || (input->dims[1] != 3 && input->dims[1] != 0))
    return makeError(spec.modelPath + ": not a YOLOv8-seg network: " + kExpectedLayout + "; its input " + input->name +
                     " has " + std::to_string(input->dims.size()) + " dimensions" +
                     (input->dims.size() > 1 ? ", " + std::to_string(input->dims[1]) + " channels" : ""));
  const auto side = [](long long d) { return d > 0 ? int(std::min<long long>(d, kMaxInputSide + 1)) : kDefaultInputSide; };
  s->inputSize_ = cv::Size(side(input->dims[3]), side(input->dims[2]));
  if (s->inputSize_.width > kMaxInputSide || s->inputSize_.height > kMaxInputSide)
    return makeError(spec.modelPath + ": its input " + input->name + " is " + std::to_string(input->dims[3]) + " x " +
                     std::to_string(input->dims[2]) + " pixels, more than " + std::to_string(kMaxInputSide) + " a side");

  // The outputs' shapes for that input, without running the network.
  std::vector<std::vector<int>> shapes;
  failure = module->outputShapes(s->net_.get(), s->inputSize_.height, s->inputSize_.width, shapes, error);
  if (failure != DnnFailure::None)
    return makeError(spec.modelPath + ": OpenCV cannot work out the network's output shapes: " +
                     (failure == DnnFailure::OpenCv ? oneLine(error) : error));
  auto layout = checkLayout(shapes, s->outputNames_);
  if (!layout) return makeError(spec.modelPath + ": " + layout.error());
  s->classCount_ = layout->nc;

  if (!spec.classesPath.empty()) {
    auto names = readClassNames(spec.classesPath);
    if (!names) return makeError("onnx segmenter: " + names.error());
    if (int(names->size()) != s->classCount_)
      return makeError(spec.classesPath + ": names " + std::to_string(names->size()) + " classes, the network " +
                       spec.modelPath + " scores " + std::to_string(s->classCount_));
    s->classNames_ = std::move(names).value();
  } else {
    for (int k = 0; k < s->classCount_; ++k) s->classNames_.push_back("class_" + std::to_string(k));
  }
  return s;
}

Result<std::vector<NetworkInstance>> OnnxSegmenter::detect(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return makeError("onnx segmenter: the frame has no colour image");
  // Letterbox as ultralytics does: scale to fit, centre, grey 114 borders.
  const double r = std::min(double(inputSize_.width) / bgr.cols, double(inputSize_.height) / bgr.rows);
  const int newW = std::max(1, int(std::lround(bgr.cols * r)));
  const int newH = std::max(1, int(std::lround(bgr.rows * r)));
  const int left = int(std::lround((inputSize_.width - newW) / 2.0 - 0.1));
  const int top = int(std::lround((inputSize_.height - newH) / 2.0 - 0.1));
  cv::Mat resized, boxed;
  cv::resize(bgr, resized, cv::Size(newW, newH), 0, 0, cv::INTER_LINEAR);
  cv::copyMakeBorder(resized, boxed, top, inputSize_.height - newH - top, left, inputSize_.width - newW - left,
                     cv::BORDER_CONSTANT, cv::Scalar(114, 114, 114));

  std::vector<cv::Mat> outs;
  std::string error;
  if (const DnnFailure failure = dnn_->forward(net_.get(), boxed, outputNames_, outs, error); failure != DnnFailure::None)
    return makeError(modelPath_ + ": running the network failed: " + (failure == DnnFailure::OpenCv ? oneLine(error) : error));
  std::vector<std::vector<int>> shapes;
  for (const auto& o : outs) shapes.push_back(shapeOf(o));
  auto layout = checkLayout(shapes, outputNames_);
  if (!layout) return makeError(modelPath_ + ": " + layout.error());
  if (layout->nc != classCount_)
    return makeError(modelPath_ + ": the network scored " + std::to_string(layout->nc) + " classes, " +
                     std::to_string(classCount_) + " when it was opened");
  const int nc = layout->nc, nm = layout->nm;
  const cv::Mat& candOut = outs[layout->candidates];
  const cv::Mat& protoOut = outs[layout->prototypes];
  const int values = candOut.size[1], count = candOut.size[2];
  cv::Mat candidates;  // one row per candidate
  cv::transpose(cv::Mat(values, count, CV_32F, const_cast<float*>(candOut.ptr<float>())), candidates);

  // Candidates above the threshold, boxes in frame pixels.
  std::vector<int> rows, classes;
  std::vector<float> scores;
  std::vector<cv::Rect2d> boxes, nmsBoxes;
  const double offset = std::max(bgr.cols, bgr.rows) + 1.0;  // class-aware NMS: classes never overlap
  for (int i = 0; i < count; ++i) {
    const float* c = candidates.ptr<float>(i);
    const float* best = std::max_element(c + 4, c + 4 + nc);
    if (!(*best >= params_.confidenceThreshold)) continue;
    const double x0 = (c[0] - c[2] / 2 - left) / r, y0 = (c[1] - c[3] / 2 - top) / r;
    const double x1 = (c[0] + c[2] / 2 - left) / r, y1 = (c[1] + c[3] / 2 - top) / r;
    const cv::Rect2d box(cv::Point2d(std::clamp(x0, 0.0, double(bgr.cols)), std::clamp(y0, 0.0, double(bgr.rows))),
                         cv::Point2d(std::clamp(x1, 0.0, double(bgr.cols)), std::clamp(y1, 0.0, double(bgr.rows))));
    if (!(box.width > 0 && box.height > 0)) continue;
    const int cls = int(best - (c + 4));
    rows.push_back(i);
    classes.push_back(cls);
    scores.push_back(*best);
    boxes.push_back(box);
    nmsBoxes.emplace_back(box.x + cls * offset, box.y + cls * offset, box.width, box.height);
  }
  std::vector<int> kept;
  dnn_->nms(nmsBoxes, scores, params_.confidenceThreshold, params_.nmsIou, kept, 1.f, params_.maxObjects);
  std::sort(kept.begin(), kept.end(), [&](int a, int b) { return scores[a] > scores[b]; });

  // Masks: sigmoid(coefficients . prototypes), sampled at the box's frame pixels. The affine
  // map takes a frame pixel to the prototypes' grid: frame -> letterboxed input -> prototypes.
  const int mh = protoOut.size[2], mw = protoOut.size[3];
  const cv::Mat protos(nm, mh * mw, CV_32F, const_cast<float*>(protoOut.ptr<float>()));
  const double sx = double(mw) / inputSize_.width, sy = double(mh) / inputSize_.height;
  const float t = std::clamp(params_.maskThreshold, 1e-6f, 1 - 1e-6f);
  const double logitThreshold = std::log(t / (1 - t));  // sigmoid(x) > t  <=>  x > this
  std::vector<NetworkInstance> instances;
  for (int k : kept) {
    NetworkInstance inst;
    inst.classId = classes[k];
    inst.className = classNames_[size_t(classes[k])];
    inst.score = scores[k];
    const cv::Rect2d& b = boxes[k];
    const int bx0 = int(std::floor(b.x)), by0 = int(std::floor(b.y));
    const int bx1 = std::min(bgr.cols, int(std::ceil(b.x + b.width))), by1 = std::min(bgr.rows, int(std::ceil(b.y + b.height)));
    inst.box = cv::Rect(bx0, by0, bx1 - bx0, by1 - by0);
    const cv::Mat coefficients(1, nm, CV_32F, candidates.ptr<float>(rows[k]) + 4 + nc);
    const cv::Mat product = coefficients * protos;
    const cv::Mat logits = product.reshape(1, mh);
    const cv::Matx23d toProto(r * sx, 0, ((bx0 + 0.5) * r + left) * sx - 0.5,  //
                              0, r * sy, ((by0 + 0.5) * r + top) * sy - 0.5);
    cv::Mat sampled;
    cv::warpAffine(logits, sampled, toProto, inst.box.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    inst.mask = sampled > logitThreshold;
    instances.push_back(std::move(inst));
  }
  return instances;
}

Result<Segmentation> OnnxSegmenter::segment(const Frame& frame) {
  auto found = detect(frame.bgr);
  if (!found) return Error{found.error()};
  const std::vector<NetworkInstance>& instances = *found;

  // Paint best first: a pixel goes to the highest-scoring mask that covers it.
  cv::Mat owner(frame.height(), frame.width(), CV_32S, cv::Scalar(-1));
  std::vector<int> pixels(instances.size(), 0);
  for (size_t i = 0; i < instances.size(); ++i) {
    const NetworkInstance& inst = instances[i];
    for (int y = 0; y < inst.box.height; ++y) {
      const uchar* m = inst.mask.ptr<uchar>(y);
      int* o = owner.ptr<int>(inst.box.y + y) + inst.box.x;
      for (int x = 0; x < inst.box.width; ++x)
        if (m[x] && o[x] < 0) {
          o[x] = int(i);
          ++pixels[i];
        }
    }
  }
  std::vector<size_t> order;
  for (size_t i = 0; i < instances.size(); ++i)
    if (pixels[i] > 0) order.push_back(i);
  if (order.empty())
    return makeError("onnx segmenter: " + modelPath_ + " found no object with a score of at least " +
                     formatGeneral(params_.confidenceThreshold) + " in " + frame.source);
  // Left to right by box centre, as the other segmenters number their objects.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return instances[a].box.x * 2 + instances[a].box.width < instances[b].box.x * 2 + instances[b].box.width;
  });
  std::map<int, int> perClass, seen;
  for (size_t i : order) ++perClass[instances[i].classId];

  Segmentation seg;
  seg.labels = cv::Mat::zeros(frame.height(), frame.width(), CV_32S);
  std::vector<int> labelOf(instances.size(), 0);
  for (size_t k = 0; k < order.size(); ++k) {
    const NetworkInstance& inst = instances[order[k]];
    labelOf[order[k]] = int(k) + 1;
    ObjectInfo info;
    info.label = int(k) + 1;
    info.name = inst.className;
    if (perClass[inst.classId] > 1) info.name += "_" + std::to_string(++seen[inst.classId]);
    for (const ObjectInfo& known : naming_.known)
      if (!known.name.empty() && (known.name == info.name || known.name == inst.className)) info.fragile = known.fragile;
    seg.objects.push_back(info);
  }
  for (int y = 0; y < owner.rows; ++y) {
    const int* o = owner.ptr<int>(y);
    int* l = seg.labels.ptr<int>(y);
    for (int x = 0; x < owner.cols; ++x)
      if (o[x] >= 0) l[x] = labelOf[size_t(o[x])];
  }
  return seg;
}

}  // namespace gw::segmentation

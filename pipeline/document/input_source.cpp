// Fills the format registry and opens inputs through it (see the header).
#include "document/input_source.h"

#include "recordings/recording_format.h"
#include "segmentation/onnx_segmenter.h"
#include "sensors/file_formats.h"

#include <algorithm>
#include <mutex>

namespace gw::document {

const sensors::FormatRegistry& inputFormats() {
  static const sensors::FormatRegistry registry = [] {
    sensors::FormatRegistry r;
    r.add(std::make_unique<sensors::KittiFrameFormat>());
    r.add(std::make_unique<sensors::SceneFileFormat>());
    r.add(std::make_unique<sensors::PcdFormat>());
    r.add(std::make_unique<sensors::RgbdPairFormat>());
    r.add(std::make_unique<sensors::RgbdLidarFormat>());
    r.add(std::make_unique<recordings::RecordingFormat>());
    return r;
  }();
  return registry;
}

Result<std::string> classifyInput(const std::vector<std::string>& paths) {
  auto format = inputFormats().find(paths);
  if (!format) return Error{format.error()};
  return (*format)->name();
}

Result<OpenedInput> openInput(const std::vector<std::string>& paths, const sensors::FormatOptions& options) {
  auto format = inputFormats().find(paths);
  if (!format) return Error{format.error()};
  auto opened = (*format)->open(paths, options);
  if (!opened) return Error{opened.error()};
  OpenedInput in;
  in.paths = paths;
  in.kind = (*format)->name();
  in.source = std::move(opened->source);
  in.scene = std::move(opened->scene);
  in.masksPath = std::move(opened->masksPath);
  for (const auto& o : opened->objects) in.naming.known.push_back({o.label, o.name, o.fragile});
  in.task = std::move(opened->task);
  in.topics = std::move(opened->topics);
  in.chosen = std::move(opened->chosen);
  return in;
}

std::unique_ptr<segmentation::Segmenter> makeSegmenter(const std::string& masksPath, const segmentation::ObjectNaming& naming,
                                                       const segmentation::TabletopParams& params) {
  if (sensors::lowerExtension(masksPath) == ".txt") return std::make_unique<segmentation::KittiLabelSegmenter>(masksPath);
  if (!masksPath.empty()) return std::make_unique<segmentation::MaskFileSegmenter>(masksPath, naming);
  return std::make_unique<segmentation::TabletopSegmenter>(params, naming);
}

Result<std::unique_ptr<segmentation::Segmenter>> makeSegmenter(const std::string& choice, const std::string& masksPath,
                                                               const segmentation::ObjectNaming& naming,
                                                               const segmentation::TabletopParams& params) {
  if (choice.empty()) return makeSegmenter(masksPath, naming, params);
  if (choice.rfind("onnx:", 0) == 0) {
    auto spec = segmentation::parseOnnxSpec(choice.substr(5));
    if (!spec) return Error{spec.error()};
    auto onnx = segmentation::OnnxSegmenter::open(*spec, naming);
    if (!onnx) return Error{onnx.error()};
    return std::unique_ptr<segmentation::Segmenter>(std::move(onnx).value());
  }
  return makeError("--segmenter: expected onnx:MODEL.onnx[:CLASSES.txt], got '" + choice + "'");
}

Result<segmentation::Segmentation> ShowAnywaySegmenter::segment(const Frame& frame) {
  auto result = inner_->segment(frame);
  if (result) return result;
  failure_ = result.error();
  segmentation::Segmentation none;
  none.labels = cv::Mat::zeros(frame.height(), frame.width(), CV_32S);
  return none;
}

namespace {

// The confidence maps that the workbench's frames are perceived into, so that a stream's frame
// reuses the five frame-size buffers (12 MB at 640x480) of a frame before it instead of faulting
// fresh pages in. A map stays shared with the SceneState that shows it; runPerceptionInto gives a
// frame whose map is still held fresh buffers instead of overwriting them. The pool keeps a few
// maps, so that while one scene is shown the next frame takes an older, released one.
class ConfidenceMapPool {
 public:
  // A map no scene holds any more, when there is one (else an empty map).
  confidence::ConfidenceMap take() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = maps_.begin(); it != maps_.end(); ++it)
      if (!heldElsewhere(*it)) {
        confidence::ConfidenceMap map = std::move(*it);
        maps_.erase(it);
        return map;
      }
    return {};
  }

  // Keeps `map` (sharing its buffers with the scene that shows it) for a later frame.
  void give(const confidence::ConfidenceMap& map) {
    std::lock_guard<std::mutex> lock(mutex_);
    maps_.push_back(map);
    if (maps_.size() > kMaps) maps_.erase(maps_.begin());  // the oldest
  }

  static ConfidenceMapPool& instance() {
    static ConfidenceMapPool pool;
    return pool;
  }

 private:
  static constexpr size_t kMaps = 3;
  static bool heldElsewhere(const confidence::ConfidenceMap& map) {
    const auto held = [](const cv::Mat& m) { return m.u && m.u->refcount > 1; };
    if (held(map.confidence)) return true;
    return std::any_of(map.entropy.begin(), map.entropy.end(), held);
  }

  std::mutex mutex_;
  std::vector<confidence::ConfidenceMap> maps_;
};

}  // namespace

Result<std::shared_ptr<SceneState>> perceiveFrame(const OpenedInput& input, int index,
                                                  const perception::PerceptionOptions& options) {
  std::vector<Frame> history;
  for (int i = std::max(0, index - kHistoryFrames); i < index; ++i) {
    auto f = input.source->frame(i);
    if (!f) return Error{f.error()};
    history.push_back(std::move(f).value());
  }
  auto frame = input.source->frame(index);
  if (!frame) return Error{frame.error()};
  std::vector<const Frame*> previous;
  for (const auto& f : history) previous.push_back(&f);
  ShowAnywaySegmenter segmenter(makeSegmenter(input));
  perception::PerceptionResult result;
  result.confidence = ConfidenceMapPool::instance().take();
  auto status = perception::runPerceptionInto(std::move(frame).value(), previous, segmenter, options, result);
  if (!status) return Error{status.error()};
  ConfidenceMapPool::instance().give(result.confidence);
  auto state = SceneState::create(std::move(result));
  if (state) state.value()->setSegmentationNote(segmenter.failure());
  return state;
}

}  // namespace gw::document

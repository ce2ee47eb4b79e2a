// What the workbench opens (a scene description, an organized PCD, an RGB-D pair, a KITTI frame
// folder, a ROS 1 bag or ROS 2 MCAP recording), each made into a FrameSource, with the segmenter
// and object names that go with it, by the format registry (sensors/frame_format.h) that this
// file fills. Knows no widgets: the file dialog, drag and drop and `groundwork screenshot` all
// come here.
#pragma once

#include "core/result.h"
#include "document/scene_state.h"
#include "perception/perception.h"
#include "segmentation/segmentation.h"
#include "sensors/frame_format.h"
#include "sensors/frame_source.h"
#include "sensors/scene_description.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::document {

// The kind of a live stream's input (the formats name the others: "scene", "pcd", ...).
inline constexpr const char* kLiveKind = "live";

struct OpenedInput {
  std::vector<std::string> paths;  // as given
  std::string kind;                // the format's name, or kLiveKind
  std::shared_ptr<sensors::FrameSource> source;
  std::optional<sensors::SceneDescription> scene;
  std::string masksPath;  // a label image, or KITTI's label_2.txt
  segmentation::ObjectNaming naming;
  std::string task;                // the scene file's task; "" when it has none
  std::vector<sensors::TopicInfo> topics;   // a recording's topics; empty for files
  sensors::TopicChoice chosen;              // the topics a recording's frames are made from
  std::optional<segmentation::WorkspaceBox> workspace;  // the built-in segmenter's, when set

  std::string describe() const { return source ? source->describe() : std::string(); }
};

// One frame held in memory: the snapshot of a live stream that perception works on, so that the
// stream (which lives on the GUI thread) is never read from the perception thread.
class SnapshotSource : public sensors::FrameSource {
 public:
  SnapshotSource(Frame frame, std::string description)
      : frame_(std::move(frame)), description_(std::move(description)) {}
  std::string describe() const override { return description_; }
  int frameCount() const override { return 1; }
  double frameRateHz() const override { return 0; }
  Result<Frame> frame(int index) override {
    if (index != 0) return makeError(description_ + ": a snapshot has only frame 0");
    return frame_;
  }

 private:
  Frame frame_;
  std::string description_;
};

// Every format Groundwork opens, in the order they are tried.
const sensors::FormatRegistry& inputFormats();

// The name of the format that takes `paths`, without reading them (from names and folder
// contents): "scene", "pcd", "rgbd", "kitti", "recording".
Result<std::string> classifyInput(const std::vector<std::string>& paths);

// Opens and checks the input (a scene file is parsed whole; the first frame is not read yet).
Result<OpenedInput> openInput(const std::vector<std::string>& paths,
                              const sensors::FormatOptions& options = {});

// The segmenter for an input, the one choice the workbench and every command make: KITTI's
// label_2.txt, else the mask file (label PNG, COCO JSON, folder of PNGs) when masks are named,
// else the built-in segmenter (tables and rooms; LiDAR clusters) with `params`.
std::unique_ptr<segmentation::Segmenter> makeSegmenter(const std::string& masksPath, const segmentation::ObjectNaming& naming,
                                                       const segmentation::TabletopParams& params = {});
inline std::unique_ptr<segmentation::Segmenter> makeSegmenter(const OpenedInput& input) {
  segmentation::TabletopParams params;
  params.workspace = input.workspace;
  return makeSegmenter(input.masksPath, input.naming, params);
}
// The same with the user's choice of segmenter (`--segmenter`): "onnx:MODEL.onnx[:CLASSES.txt]",
// a YOLOv8-seg network (segmentation/onnx_segmenter.h), loaded and checked here; "" = the choice
// above. An unknown choice, a missing model or a network of another layout is an error.
Result<std::unique_ptr<segmentation::Segmenter>> makeSegmenter(const std::string& choice, const std::string& masksPath,
                                                               const segmentation::ObjectNaming& naming,
                                                               const segmentation::TabletopParams& params = {});

// A frame in which the segmenter finds no object is still worth showing: this one answers with
// no objects when the inner segmenter fails, and keeps the inner one's reason.
class ShowAnywaySegmenter : public segmentation::Segmenter {
 public:
  explicit ShowAnywaySegmenter(std::unique_ptr<segmentation::Segmenter> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  Result<segmentation::Segmentation> segment(const Frame& frame) override;
  const std::string& failure() const { return failure_; }

 private:
  std::unique_ptr<segmentation::Segmenter> inner_;
  std::string failure_;
};

// Previous frames a sequence's temporal term sees.
constexpr int kHistoryFrames = 2;

// Reads frame `index` of `input` (and up to kHistoryFrames before it, for the temporal term) and
// perceives it; a frame in which no object is found is still a scene, with the segmenter's note.
// The confidence map reuses the buffers of an earlier frame's map once no scene holds it any more
// (a pool of a few maps, shared by every caller); a map a scene still holds is never overwritten.
Result<std::shared_ptr<SceneState>> perceiveFrame(const OpenedInput& input, int index,
                                                  const perception::PerceptionOptions& options);

}  // namespace gw::document

// One perceived frame as the workbench holds it: the perception result and what is derived from
// it (the verifier's scene, its scene.json, the image sent to the VLM), kept consistent when
// the operator moves a marker or names an object. No widgets: the views read it, the tests drive it.
#pragma once

#include "core/result.h"
#include "document/prompt_image.h"
#include "models/backend.h"
#include "perception/perception.h"
#include "plan/scene.h"

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::document {

// What hovering a pixel shows.
struct PixelReadout {
  int u = 0, v = 0;
  bool inside = false;    // the pixel is in the image
  bool hasPoint = false;  // and has a 3D point
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  double confidence = 0;
  std::array<double, 4> entropy{};  // H1..H4
  std::string object;               // the mask it lies in; "" for background

  std::string text() const;  // one line for the status strip
};

class SceneState {
 public:
  // Builds the verifier's scene (with the voxel-sampled cloud as obstacles) from the result.
  static Result<std::shared_ptr<SceneState>> create(perception::PerceptionResult perception);

  const perception::PerceptionResult& perception() const { return perception_; }
  const Frame& frame() const { return perception_.frame; }
  const std::vector<markers::ObjectMarker>& markers() const { return perception_.markers; }
  const plan::Scene& planScene() const { return planScene_; }
  const nlohmann::json& sceneJson() const { return sceneJson_; }
  // SHA-256 of the obstacle cloud's points (x, y, z as 32-bit floats, in order); "" without one.
  // An approval binds it beside the scene.
  const std::string& cloudSha256() const { return cloudSha256_; }
  // Why the segmenter found no object, when it failed and the frame is shown without any.
  const std::string& segmentationNote() const { return segmentationNote_; }
  void setSegmentationNote(std::string note) { segmentationNote_ = std::move(note); }
  // Where the operator dropped each corrected marker (object index -> pixel): replaying these
  // re-picks the same points.
  const std::map<std::size_t, cv::Point>& corrections() const { return corrections_; }

  PixelReadout readout(int u, int v) const;

  // The marker nearest to `px` within `radiusPx` (image pixels), -1 when none.
  int markerNear(const cv::Point2d& px, double radiusPx) const;

  // The operator dragged object `index`'s marker to `px`: re-picks the most confident 3D point
  // there (repickMarker), marks the object operator-corrected and rebuilds the derived scenes.
  Status moveMarker(std::size_t index, cv::Point px);
  // Puts object `index`'s marker back as it was (an undone or redone move): the marker and its
  // correction (none: the marker the perception picked).
  Status restoreMarker(std::size_t index, const markers::ObjectMarker& marker, std::optional<cv::Point> correction);

  // The operator names object `index` (and marks it fragile or not): the name goes into the
  // segmentation, the marker, the annotated image and the derived scenes. Refused for an empty
  // name, one over 64 characters or with control characters, and one another object has.
  Status renameObject(std::size_t index, const std::string& name, bool fragile);

  // The annotated image for the VLM, in `format`: encoded once for this frame and kept until the
  // image changes (a moved marker, a named object).
  Result<std::vector<models::ChatImage>> promptImages(ImageFormat format = ImageFormat::Png) const;

  // The object a plan step refers to: the one it names, else the one whose marker is nearest (in
  // the base frame's x-y plane) to the step's target within `radiusM`; -1 when none.
  int objectForStep(const std::string& objectName, const std::optional<Eigen::Vector3d>& target,
                    double radiusM = 0.05) const;

 private:
  perception::PerceptionResult perception_;
  plan::Scene planScene_;
  nlohmann::json sceneJson_;
  std::shared_ptr<const plan::ObstacleCloud> cloud_;
  std::string cloudSha256_;
  std::string segmentationNote_;
  std::map<std::size_t, cv::Point> corrections_;
  mutable std::map<ImageFormat, models::ChatImage> encoded_;  // promptImages' encodings of `annotated`

  Status rebuildScenes();
};

}  // namespace gw::document

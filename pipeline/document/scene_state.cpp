#include "document/scene_state.h"

#include "perception/object_points.h"
#include "core/encoding.h"
#include "core/numbers.h"
#include "core/sha256.h"


#include <cmath>
#include <map>
#include <cstdio>
#include <cstring>

namespace gw::document {

std::string PixelReadout::text() const {
  if (!inside) return "";
  const std::string px = "px (" + std::to_string(u) + ", " + std::to_string(v) + ")";
  const std::string name = object.empty() ? "" : "  " + object;
  if (!hasPoint) return px + "  no 3D point" + name;
  auto f = [](double x) { return formatFixed(x, 3); };
  auto point = [&](const Eigen::Vector3d& p) { return "[" + f(p.x()) + ", " + f(p.y()) + ", " + f(p.z()) + "]"; };
  return px + "  camera " + point(camera) + "  base " + point(base) + "  C " + f(confidence) + "  H1 " +
         f(entropy[0]) + "  H2 " + f(entropy[1]) + "  H3 " + f(entropy[2]) + "  H4 " + f(entropy[3]) + name;
}

Result<std::shared_ptr<SceneState>> SceneState::create(perception::PerceptionResult perception) {
  auto state = std::make_shared<SceneState>();
  state->perception_ = std::move(perception);
  std::vector<Eigen::Vector3f> points;
  if (const auto& cloud = state->perception_.cloudBase) {
    points.reserve(cloud->size());
    for (const auto& p : cloud->points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
  }
  if (!points.empty()) {
    state->cloud_ = plan::ObstacleCloud::fromPoints(points);
    std::string bytes(points.size() * 3 * sizeof(float), '\0');
    for (std::size_t i = 0; i < points.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const float v = points[i][k];
        std::memcpy(&bytes[(i * 3 + static_cast<std::size_t>(k)) * sizeof(float)], &v, sizeof(float));
      }
    state->cloudSha256_ = sha256Hex(bytes);
  }
  if (auto st = state->rebuildScenes(); !st) return Error{st.error()};
  return state;
}

Status SceneState::rebuildScenes() {
  encoded_.clear();  // the annotated image was drawn anew
  sceneJson_ = gw::perception::sceneJson(perception_, "");
  const std::string origin = perception_.frame.source.empty() ? "the perceived frame" : perception_.frame.source;
  auto scene = plan::sceneFromJson(sceneJson_, "", false);
  if (!scene) return makeError(origin + ": " + scene.error());
  planScene_ = std::move(scene).value();
  planScene_.cloud = cloud_;
  // Each object's points, as perceive writes them to objects_base.pcd: what the verifier's
  // collision, grasp and support checks judge.
  std::map<std::uint32_t, plan::SceneObject*> byLabel;
  for (auto& o : planScene_.objects)
    if (o.label > 0) byLabel[static_cast<std::uint32_t>(o.label)] = &o;
  for (const auto& p : gw::perception::objectPoints(perception_).points)
    if (const auto it = byLabel.find(p.label); it != byLabel.end()) it->second->points.emplace_back(p.x, p.y, p.z);
  return {};
}

PixelReadout SceneState::readout(int u, int v) const {
  PixelReadout r;
  r.u = u;
  r.v = v;
  const Frame& f = perception_.frame;
  r.inside = u >= 0 && v >= 0 && u < f.width() && v < f.height();
  if (!r.inside) return r;
  const cv::Mat& labels = perception_.segmentation.labels;
  if (!labels.empty() && labels.rows == f.height() && labels.cols == f.width()) {
    const int label = labels.at<int>(v, u);
    const auto& objects = perception_.segmentation.objects;
    if (label > 0 && label <= static_cast<int>(objects.size()))
      r.object = objects[static_cast<std::size_t>(label - 1)].name;
  }
  r.hasPoint = f.hasPoint(u, v);
  if (!r.hasPoint) return r;
  r.camera = f.pointCamera(u, v);
  r.base = f.pointBase(u, v);
  const confidence::ConfidenceMap& c = perception_.confidence;
  if (!c.confidence.empty()) r.confidence = c.confidence.at<double>(v, u);
  for (std::size_t k = 0; k < 4; ++k)
    if (!c.entropy[k].empty()) r.entropy[k] = c.entropy[k].at<double>(v, u);
  return r;
}

int SceneState::markerNear(const cv::Point2d& px, double radiusPx) const {
  int best = -1;
  double bestD = radiusPx;
  for (std::size_t i = 0; i < perception_.markers.size(); ++i) {
    const markers::ObjectMarker& m = perception_.markers[i];
    if (!m.hasMarker()) continue;
    const cv::Point2d d = cv::Point2d(m.marker().px) - px;
    const double dist = std::hypot(d.x, d.y);
    if (dist <= bestD) {
      bestD = dist;
      best = static_cast<int>(i);
    }
  }
  return best;
}

Status SceneState::moveMarker(std::size_t index, cv::Point px) {
  if (index >= perception_.markers.size())
    return makeError("there is no object " + std::to_string(index + 1) + " to move the marker of");
  const Frame& f = perception_.frame;
  if (px.x < 0 || px.y < 0 || px.x >= f.width() || px.y >= f.height())
    return makeError("pixel (" + std::to_string(px.x) + ", " + std::to_string(px.y) + ") is outside the image");
  markers::ObjectMarker moved = markers::repickMarker(f, perception_.segmentation, perception_.confidence,
                                    perception_.markers[index], px);
  if (!moved.hasMarker())
    return makeError("no 3D point near (" + std::to_string(px.x) + ", " + std::to_string(px.y) +
                     "): the marker of " + moved.object.name + " stays where it was");
  moved.operatorCorrected = true;
  const markers::ObjectMarker previous = perception_.markers[index];
  perception_.markers[index] = std::move(moved);
  perception_.annotated = markers::renderAnnotatedImage(f, perception_.markers);
  if (auto st = rebuildScenes(); !st) {
    perception_.markers[index] = previous;
    perception_.annotated = markers::renderAnnotatedImage(f, perception_.markers);
    (void)rebuildScenes();
    return st;
  }
  corrections_[index] = px;
  return {};
}

Status SceneState::restoreMarker(std::size_t index, const markers::ObjectMarker& marker,
                                 std::optional<cv::Point> correction) {
  if (index >= perception_.markers.size())
    return makeError("there is no object " + std::to_string(index + 1) + " to put the marker of back");
  const markers::ObjectMarker previous = perception_.markers[index];
  perception_.markers[index] = marker;
  perception_.annotated = markers::renderAnnotatedImage(perception_.frame, perception_.markers);
  if (auto st = rebuildScenes(); !st) {
    perception_.markers[index] = previous;
    perception_.annotated = markers::renderAnnotatedImage(perception_.frame, perception_.markers);
    (void)rebuildScenes();
    return st;
  }
  if (correction) corrections_[index] = *correction;
  else corrections_.erase(index);
  return {};
}

Status SceneState::renameObject(std::size_t index, const std::string& name, bool fragile) {
  if (index >= perception_.markers.size())
    return makeError("there is no object " + std::to_string(index + 1) + " to name");
  const auto first = name.find_first_not_of(" \t");
  const std::string trimmed = first == std::string::npos ? "" : name.substr(first, name.find_last_not_of(" \t") - first + 1);
  if (trimmed.empty()) return makeError("an object needs a name");
  if (trimmed.size() > 64) return makeError("'" + truncateUtf8(trimmed, 64) + "...' is longer than 64 characters");
  for (unsigned char c : trimmed)
    if (c < 0x20 || c == 0x7f) return makeError("an object's name cannot hold control characters");
  for (std::size_t i = 0; i < perception_.markers.size(); ++i)
    if (i != index && perception_.markers[i].object.name == trimmed)
      return makeError("another object is already called '" + trimmed + "'");
  markers::ObjectMarker& m = perception_.markers[index];
  const segmentation::ObjectInfo before = m.object;
  auto apply = [&](const segmentation::ObjectInfo& info) {
    m.object.name = info.name;
    m.object.fragile = info.fragile;
    for (auto& o : perception_.segmentation.objects)
      if (o.label == m.object.label) o.name = info.name, o.fragile = info.fragile;
    perception_.annotated = markers::renderAnnotatedImage(perception_.frame, perception_.markers);
    return rebuildScenes();
  };
  if (auto st = apply({before.label, trimmed, fragile}); !st) {
    (void)apply(before);
    return st;
  }
  return {};
}

Result<std::vector<models::ChatImage>> SceneState::promptImages(ImageFormat format) const {
  auto cached = encoded_.find(format);
  if (cached == encoded_.end()) {
    auto image = encodeChatImage(perception_.annotated, format);
    if (!image) return makeError("the annotated image: " + image.error());
    cached = encoded_.emplace(format, std::move(*image)).first;
  }
  return std::vector<models::ChatImage>{cached->second};
}

int SceneState::objectForStep(const std::string& objectName, const std::optional<Eigen::Vector3d>& target,
                              double radiusM) const {
  const auto& objects = planScene_.objects;
  auto markerIndexOf = [&](const std::string& name) {
    for (std::size_t i = 0; i < perception_.markers.size(); ++i)
      if (perception_.markers[i].object.name == name) return static_cast<int>(i);
    return -1;
  };
  if (!objectName.empty()) {
    const int k = planScene_.find(objectName);
    if (k >= 0) return markerIndexOf(objects[static_cast<std::size_t>(k)].name);
  }
  if (!target) return -1;
  int best = -1;
  double bestD = radiusM;
  for (const auto& o : objects) {
    const double d = (o.marker.head<2>() - target->head<2>()).norm();
    if (d <= bestD) {
      bestD = d;
      best = markerIndexOf(o.name);
    }
  }
  return best;
}

}  // namespace gw::document

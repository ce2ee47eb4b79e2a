#include "plan/scene.h"

#include "plan/object_points.h"
#include "core/encoding.h"
#include "core/json_limits.h"

#include "core/files.h"
#include "core/json_geometry.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>

namespace gw::plan {

bool Box::contains(const Eigen::Vector3d& p, double margin) const {
  return (p.array() >= min.array() - margin).all() && (p.array() <= max.array() + margin).all();
}

double Box::distanceTo(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = (min - p).cwiseMax(p - max).cwiseMax(0.0);
  return d.norm();
}

Box Box::grown(double margin) const {
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(margin);
  return {min - m, max + m};
}

std::string normalizedObjectName(const std::string& name) {
  std::string s;
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    s += (c == '_' || c == '-') ? ' ' : static_cast<char>(std::tolower(u));
  }
  auto trim = [](std::string& t) {
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
    std::size_t i = 0;
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) ++i;
    t.erase(0, i);
  };
  trim(s);
  for (const char* article : {"the ", "a ", "an "})
    if (s.rfind(article, 0) == 0) s.erase(0, std::char_traits<char>::length(article));
  trim(s);
  auto endsWith = [&](const char* e) {
    const std::size_t n = std::char_traits<char>::length(e);
    return s.size() > n && s.compare(s.size() - n, n, e) == 0;
  };
  if (endsWith("sses") || endsWith("xes") || endsWith("ches") || endsWith("shes"))
    s.resize(s.size() - 2);
  else if (endsWith("s") && !endsWith("ss") && !endsWith("us"))
    s.pop_back();
  return s;
}

int Scene::find(const std::string& name) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return static_cast<int>(i);
  const std::string key = normalizedObjectName(name);
  if (key.empty()) return -1;
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (normalizedObjectName(objects[i].name) == key) return static_cast<int>(i);
  // "red mug" for "mug": accepted only when exactly one object fits.
  int match = -1;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string n = normalizedObjectName(objects[i].name);
    const bool fits = (" " + key + " ").find(" " + n + " ") != std::string::npos ||
                      (" " + n + " ").find(" " + key + " ") != std::string::npos;
    if (!fits) continue;
    if (match >= 0) return -1;
    match = static_cast<int>(i);
  }
  return match;
}

std::optional<double> Scene::heightAboveTable(const Eigen::Vector3d& p) const {
  if (!tablePlane) return std::nullopt;
  return tablePlane->head<3>().dot(p) + (*tablePlane)[3];
}

namespace {

Result<ScenePoint> readPoint(const nlohmann::json& c, const std::string& what) {
  ScenePoint p;
  if (!c.is_object()) return makeError(what + ": expected an object");
  auto base = vector3FromJson(c.value("base", nlohmann::json()), what + ".base");
  if (!base) return Error{base.error()};
  p.base = *base;
  if (c.contains("px") && c["px"].is_array() && c["px"].size() == 2 && c["px"][0].is_number() &&
      c["px"][1].is_number())
    p.px = {c["px"][0].get<double>(), c["px"][1].get<double>()};
  if (c.contains("confidence") && c["confidence"].is_number())
    p.confidence = c["confidence"].get<double>();
  return p;
}

Result<SceneObject> readObject(const nlohmann::json& o, const std::string& what) {
  if (!o.is_object()) return makeError(what + ": expected an object");
  SceneObject obj;
  if (!o.contains("name") || !o["name"].is_string() || o["name"].get<std::string>().empty())
    return makeError(what + ": needs a name");
  obj.name = truncateUtf8(o["name"].get<std::string>(), 200);
  if (o.contains("label") && o["label"].is_number_integer()) obj.label = o["label"].get<int>();
  if (o.contains("fragile")) {
    if (!o["fragile"].is_boolean()) return makeError(what + ".fragile: expected true or false");
    obj.fragile = o["fragile"].get<bool>();
  }
  auto marker = vector3FromJson(o.value("marker_base", nlohmann::json()), what + ".marker_base");
  if (!marker) return Error{marker.error()};
  obj.marker = *marker;
  if (o.contains("marker_px") && o["marker_px"].is_array() && o["marker_px"].size() == 2 &&
      o["marker_px"][0].is_number() && o["marker_px"][1].is_number())
    obj.markerPx = {o["marker_px"][0].get<double>(), o["marker_px"][1].get<double>()};
  if (o.contains("confidence") && o["confidence"].is_number())
    obj.confidence = o["confidence"].get<double>();
  if (o.contains("extent_base") && !o["extent_base"].is_null()) {
    const auto& e = o["extent_base"];
    if (!e.is_object()) return makeError(what + ".extent_base: expected {min, max}");
    auto lo = vector3FromJson(e.value("min", nlohmann::json()), what + ".extent_base.min");
    auto hi = vector3FromJson(e.value("max", nlohmann::json()), what + ".extent_base.max");
    if (!lo) return Error{lo.error()};
    if (!hi) return Error{hi.error()};
    if (((*hi).array() < (*lo).array()).any())
      return makeError(what + ".extent_base: min is above max");
    obj.extent = Box{*lo, *hi};
  }
  if (o.contains("candidates") && o["candidates"].is_array()) {
    const auto& cs = o["candidates"];
    for (std::size_t i = 0; i < cs.size() && i < 64; ++i) {
      auto p = readPoint(cs[i], what + ".candidates[" + std::to_string(i) + "]");
      if (!p) return Error{p.error()};
      obj.candidates.push_back(*p);
    }
  }
  return obj;
}

Status readTable(const nlohmann::json& j, Scene& scene, const std::string& what) {
  const auto it = j.find("table_plane_base");
  if (it == j.end() || it->is_null()) return {};
  if (!it->is_array() || it->size() != 4)
    return makeError(what + ": table_plane_base must be [a, b, c, d]");
  Eigen::Vector4d plane;
  for (int i = 0; i < 4; ++i) {
    const auto& v = (*it)[static_cast<std::size_t>(i)];
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      return makeError(what + ": table_plane_base must hold 4 finite numbers");
    plane[i] = v.get<double>();
  }
  const double n = plane.head<3>().norm();
  if (n < 1e-9) return makeError(what + ": table_plane_base has a zero normal");
  scene.tablePlane = plane / n;
  return {};
}

constexpr double kExtentPointMargin = 0.01;  // m: cloud points this far outside an extent count
constexpr double kTablePointBand = 0.01;     // m: and points this close to the table do not

}  // namespace

// Each object's surface points: from the object_points file by label, else the cloud's points
// inside its extent (grown by a centimetre) that are not on the table.
Status loadObjectPoints(Scene& scene, const std::string& what) {
  if (!scene.objectPointsPath.empty() && !std::filesystem::exists(scene.objectPointsPath)) {
    // A scene copied without its object points still checks: on the cloud inside the extents.
    scene.notes.push_back(what + ": its object points " + scene.objectPointsPath +
                          " are missing; the objects' points are the cloud's inside their extents");
    scene.objectPointsPath.clear();
  }
  if (!scene.objectPointsPath.empty()) {
    auto labelled = loadLabelledPoints(scene.objectPointsPath);
    if (!labelled) return makeError(what + ": its object points: " + labelled.error());
    std::map<std::uint32_t, std::size_t> byLabel;
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      if (scene.objects[i].label > 0) byLabel[static_cast<std::uint32_t>(scene.objects[i].label)] = i;
    for (const auto& lp : *labelled) {
      const auto it = byLabel.find(lp.label);
      if (it != byLabel.end()) scene.objects[it->second].points.push_back(lp.p);
    }
    return {};
  }
  if (!scene.cloud) return {};
  const std::vector<Eigen::Vector3d> cloud = scene.cloud->points();
  for (auto& o : scene.objects) {
    if (!o.extent) continue;
    for (const auto& p : cloud) {
      if (!o.extent->contains(p, kExtentPointMargin)) continue;
      if (const auto h = scene.heightAboveTable(p); h && *h < kTablePointBand) continue;
      o.points.push_back(p);
    }
  }
  return {};
}


Result<Scene> sceneFromJson(const nlohmann::json& j, const std::string& anchor, bool loadCloud) {
  const std::string what = anchor.empty() ? std::string("scene") : anchor;
  if (!j.is_object()) return makeError(what + ": expected a JSON object");
  Scene scene;
  scene.path = anchor;
  scene.raw = j;
  if (j.contains("source") && j["source"].is_string()) scene.source = j["source"].get<std::string>();
  if (j.contains("image_size") && j["image_size"].is_array() && j["image_size"].size() == 2 &&
      j["image_size"][0].is_number_integer() && j["image_size"][1].is_number_integer()) {
    scene.width = j["image_size"][0].get<int>();
    scene.height = j["image_size"][1].get<int>();
  }
  const auto objects = j.find("objects");
  if (objects == j.end() || !objects->is_array())
    return makeError(what + ": no objects list");
  if (objects->size() > kMaxSceneObjects)
    return makeError(what + ": more than " + std::to_string(kMaxSceneObjects) + " objects");
  for (std::size_t i = 0; i < objects->size(); ++i) {
    const auto& o = (*objects)[i];
    if (o.is_object() && (!o.contains("marker_base") || o["marker_base"].is_null())) {
      scene.notes.push_back(what + ": objects[" + std::to_string(i) + "] has no 3D marker; skipped");
      if (o.contains("name") && o["name"].is_string() && !o["name"].get<std::string>().empty())
        scene.unmarked.push_back({truncateUtf8(o["name"].get<std::string>(), 200),
                                  o.contains("label") && o["label"].is_number_integer() ? o["label"].get<int>() : 0});
      continue;
    }
    auto obj = readObject(o, what + ": objects[" + std::to_string(i) + "]");
    if (!obj) return Error{obj.error()};
    scene.objects.push_back(std::move(obj).value());
  }
  if (auto st = readTable(j, scene, what); !st) return Error{st.error()};
  if (j.contains("cloud") && !j["cloud"].is_null()) {
    if (!j["cloud"].is_string() || j["cloud"].get<std::string>().empty())
      return makeError(what + ": cloud must be a file name");
    scene.cloudPath = resolveRelativeTo(anchor, j["cloud"].get<std::string>());
    if (loadCloud) {
      auto cloud = ObstacleCloud::load(scene.cloudPath);
      if (!cloud) return makeError(what + ": its cloud: " + cloud.error());
      scene.cloud = *cloud;
    }
  }
  if (j.contains("object_points") && !j["object_points"].is_null()) {
    if (!j["object_points"].is_string() || j["object_points"].get<std::string>().empty())
      return makeError(what + ": object_points must be a file name");
    scene.objectPointsPath = resolveRelativeTo(anchor, j["object_points"].get<std::string>());
  }
  if (loadCloud) {
    if (auto st = loadObjectPoints(scene, what); !st) return Error{st.error()};
  }
  scene.collisionCache = makeCollisionCache();
  return scene;
}

Result<Scene> loadScene(const std::string& path, bool loadCloud) {
  auto text = readFile(path, 64ull * 1024 * 1024);
  if (!text) return Error{text.error()};
  auto j = parseJsonBounded(*text, path);  // a scene nested a million deep is refused as it is read
  if (!j) return Error{j.error()};
  return sceneFromJson(*j, path, loadCloud);
}

}  // namespace gw::plan

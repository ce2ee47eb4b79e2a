#include "prompts/prompt_scene.h"

#include "core/files.h"
#include "core/json_geometry.h"

#include <cmath>

using nlohmann::json;

namespace gw {

namespace {

constexpr std::size_t kMaxObjects = 512;
constexpr std::size_t kMaxNameChars = 128;
constexpr std::uint64_t kMaxSceneBytes = 64ull * 1024 * 1024;

Result<PromptObject> objectFromJson(const json& o, const std::string& where) {
  if (!o.is_object()) return makeError(where + ": expected an object");
  PromptObject p;
  const auto name = o.find("name");
  if (name == o.end() || !name->is_string() || name->get_ref<const std::string&>().empty())
    return makeError(where + ": no name");
  p.name = name->get<std::string>();
  if (p.name.size() > kMaxNameChars)
    return makeError(where + ": the name is longer than " + std::to_string(kMaxNameChars) + " characters");
  if (o.contains("label") && o["label"].is_number_integer()) p.label = o["label"].get<int>();
  if (o.contains("fragile") && o["fragile"].is_boolean()) p.fragile = o["fragile"].get<bool>();
  const auto marker = o.find("marker_base");
  if (marker != o.end() && marker->is_null()) {
    p.hasMarker = false;
    return p;
  }
  auto base = vector3FromJson(marker == o.end() ? json() : *marker, where + " marker_base");
  if (!base) return Error{base.error()};
  p.markerBase = *base;
  if (auto px = o.find("marker_px"); px != o.end()) {
    if (!px->is_array() || px->size() != 2 || !(*px)[0].is_number() || !(*px)[1].is_number())
      return makeError(where + " marker_px: expected [u, v]");
    p.markerPx = {(*px)[0].get<double>(), (*px)[1].get<double>()};
  }
  if (auto c = o.find("confidence"); c != o.end() && c->is_number()) p.confidence = c->get<double>();
  if (!std::isfinite(p.confidence)) return makeError(where + " confidence: not a finite number");
  if (auto e = o.find("extent_base"); e != o.end() && e->is_object()) {
    auto lo = vector3FromJson(e->value("min", json()), where + " extent_base.min");
    auto hi = vector3FromJson(e->value("max", json()), where + " extent_base.max");
    if (!lo) return Error{lo.error()};
    if (!hi) return Error{hi.error()};
    p.hasExtent = true;
    p.extentMin = *lo;
    p.extentMax = *hi;
  }
  return p;
}

}  // namespace

Result<PromptScene> promptSceneFromJson(const json& scene, const std::string& origin) {
  if (!scene.is_object()) return makeError(origin + ": a scene must be a JSON object");
  PromptScene s;
  s.source = scene.value("source", std::string());
  if (auto size = scene.find("image_size"); size != scene.end()) {
    if (!size->is_array() || size->size() != 2 || !(*size)[0].is_number_integer() || !(*size)[1].is_number_integer())
      return makeError(origin + ": image_size must be [width, height]");
    s.width = (*size)[0].get<int>();
    s.height = (*size)[1].get<int>();
  }
  const auto objects = scene.find("objects");
  if (objects == scene.end() || !objects->is_array()) return makeError(origin + ": no 'objects' list");
  if (objects->size() > kMaxObjects)
    return makeError(origin + ": " + std::to_string(objects->size()) + " objects, more than the limit of " +
                     std::to_string(kMaxObjects));
  for (std::size_t i = 0; i < objects->size(); ++i) {
    auto object = objectFromJson((*objects)[i], origin + " object " + std::to_string(i));
    if (!object) return Error{object.error()};
    s.objects.push_back(std::move(object.value()));
  }
  if (auto plane = scene.find("table_plane_base"); plane != scene.end() && !plane->is_null()) {
    if (!plane->is_array() || plane->size() != 4) return makeError(origin + ": table_plane_base must be [a, b, c, d]");
    Eigen::Vector4d p;
    for (int i = 0; i < 4; ++i) {
      if (!(*plane)[i].is_number()) return makeError(origin + ": table_plane_base must hold numbers");
      p[i] = (*plane)[i].get<double>();
    }
    s.tablePlaneBase = p;
  }
  return s;
}

Result<PromptScene> loadPromptScene(const std::string& path) {
  auto text = readFile(path, kMaxSceneBytes);
  if (!text) return Error{text.error()};
  const json doc = json::parse(*text, nullptr, false);
  if (doc.is_discarded()) return makeError(path + ": not valid JSON");
  auto scene = promptSceneFromJson(doc, path);
  if (scene) scene->path = path;
  return scene;
}

}  // namespace gw

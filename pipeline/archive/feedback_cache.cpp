#include "archive/feedback_cache.h"

#include "archive/archive.h"
#include "archive/sqlite.h"
#include "core/json_limits.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace gw::archive {

nlohmann::json sceneSignature(const plan::Scene& scene) {
  std::vector<std::pair<std::string, Eigen::Vector3d>> objects;
  for (const auto& o : scene.objects)
    objects.emplace_back(plan::normalizedObjectName(o.name), o.marker);
  std::sort(objects.begin(), objects.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second.x() < b.second.x();
  });
  nlohmann::json out = nlohmann::json::array();
  auto mm = [](double v) { return std::round(v * 1000) / 1000; };
  for (const auto& [name, p] : objects)
    out.push_back({{"name", name}, {"marker", {mm(p.x()), mm(p.y()), mm(p.z())}}});
  return out;
}

double signatureDistance(const nlohmann::json& a, const nlohmann::json& b) {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (!a.is_array() || !b.is_array() || a.size() != b.size()) return kNever;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& x = a[i];
    const auto& y = b[i];
    if (!x.is_object() || !y.is_object() || !x.contains("name") || !x["name"].is_string() ||
        !y.contains("name") || x["name"] != y["name"])
      return kNever;
    const auto& p = x.value("marker", nlohmann::json());
    const auto& q = y.value("marker", nlohmann::json());
    if (!p.is_array() || !q.is_array() || p.size() != 3 || q.size() != 3) return kNever;
    double d2 = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      if (!p[k].is_number() || !q[k].is_number()) return kNever;
      const double d = p[k].get<double>() - q[k].get<double>();
      d2 += d * d;
    }
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

Status Archive::rememberCorrection(const std::string& task, const nlohmann::json& signature,
                                   const CachedCorrection& c, std::int64_t session) {
  if (c.text.empty()) return makeError(path() + ": a cached correction needs a text");
  auto st = db_->prepare(
      "INSERT INTO feedback_cache(task_key, scene_signature, finding_kind, correction_text,"
      " correction_json, session_id, created_at, last_used_at) VALUES(?, ?, ?, ?, ?, ?,"
      " strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))"
      " ON CONFLICT(task_key, scene_signature, finding_kind, correction_text) DO UPDATE SET"
      " uses = uses + 1, last_used_at = excluded.last_used_at, session_id = excluded.session_id");
  if (!st) return Error{st.error()};
  st->bind(1, taskKey(task)).bind(2, dumpLenient(signature)).bind(3, c.findingKind).bind(4, c.text);
  st->bind(5, c.correction.is_null() ? std::string("{}") : dumpLenient(c.correction));
  if (session > 0) st->bind(6, session);
  else st->bindNull(6);
  return st->run();
}

Result<std::vector<CachedCorrection>> Archive::lookupCorrections(const std::string& task,
                                                                 const nlohmann::json& signature,
                                                                 double maxDistance, int limit) {
  auto st = db_->prepare(
      "SELECT finding_kind, correction_text, correction_json, uses, scene_signature FROM"
      " feedback_cache WHERE task_key = ? ORDER BY uses DESC, id DESC LIMIT 500");
  if (!st) return Error{st.error()};
  st->bind(1, taskKey(task));
  std::vector<CachedCorrection> out;
  for (;;) {
    auto row = st->step();
    if (!row) return Error{row.error()};
    if (!*row) break;
    auto parsedSignature = parseJsonBounded(st->text(4), "a stored scene signature");
    const nlohmann::json stored = parsedSignature ? *parsedSignature : nlohmann::json();
    const double d = signatureDistance(signature, stored);
    if (!(d <= maxDistance)) continue;
    CachedCorrection c;
    c.findingKind = st->text(0);
    c.text = st->text(1);
    auto correction = parseJsonBounded(st->text(2), "a stored correction");
    c.correction = correction && correction->is_object() ? *correction : nlohmann::json::object();
    c.uses = static_cast<int>(st->integer(3));
    c.sceneDistance = d;
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.uses != b.uses ? a.uses > b.uses : a.sceneDistance < b.sceneDistance;
  });
  if (limit >= 0 && out.size() > static_cast<std::size_t>(limit)) out.resize(static_cast<std::size_t>(limit));
  return out;
}

}  // namespace gw::archive

// The feedback cache: corrections an archive remembers per task and scene signature. Each input
// is cut at 0x01 bytes into a stored scene signature, a stored correction, a finding kind and a
// signature to look up with; the row is written with SQL into an archive in /dev/shm, then
// Archive::lookupCorrections (what the loop asks before its first round) runs with the looked-up
// signature and with the signature of a fixed scene (sceneSignature), and signatureDistance
// compares the two signatures directly. A distance is never NaN, and what comes back is within the
// distance asked for.
#include "archive/archive.h"
#include "archive/feedback_cache.h"
#include "archive/sqlite.h"
#include "core/json_limits.h"
#include "fuzz_support.h"
#include "plan/scene.h"

#include <memory>

namespace {

gw::plan::Scene feedbackScene() {
  gw::plan::Scene scene;
  gw::plan::SceneObject mug, box;
  mug.name = "mug";
  mug.marker = {0.4, 0.1, 0.05};
  box.name = "box";
  box.marker = {0.5, -0.1, 0.04};
  scene.objects = {mug, box};
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto archive = [] {
    auto a = gw::archive::Archive::open(gw::fuzz::scratchPath("feedback.sqlite"));
    if (!a) std::abort();
    if (!(*a)->database().exec("PRAGMA synchronous = OFF")) std::abort();
    return std::shared_ptr<gw::archive::Archive>(std::move(*a));
  }();
  static const nlohmann::json fixed = gw::archive::sceneSignature(feedbackScene());
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string part[4] = {"[]", "{}", "collision", "[]"};
  std::size_t from = 0;
  for (int k = 0; k < 4; ++k) {
    const auto at = k < 3 ? text.find('\x01', from) : std::string::npos;
    part[k] = text.substr(from, at == std::string::npos ? std::string::npos : at - from);
    if (at == std::string::npos) break;
    from = at + 1;
  }
  const std::string task = "put the mug on the box";
  auto& db = archive->database();
  if (!db.exec("BEGIN") || !db.exec("DELETE FROM feedback_cache")) std::abort();
  auto st = db.prepare(
      "INSERT INTO feedback_cache(task_key, scene_signature, finding_kind, correction_text,"
      " correction_json, created_at, last_used_at) VALUES(?, ?, ?, 'lower the grip force', ?, 'x', 'x')");
  if (!st) std::abort();
  st->bind(1, gw::archive::taskKey(task)).bind(2, part[0]).bind(3, part[2]).bind(4, part[1]);
  if (!st->run() || !db.exec("COMMIT")) std::abort();
  auto asked = gw::parseJsonBounded(part[3], "fuzz");
  const nlohmann::json query = asked ? *asked : nlohmann::json();
  for (const nlohmann::json* signature : {&query, &fixed}) {
    auto found = archive->lookupCorrections(task, *signature, 0.05, 8);
    if (!found) continue;
    for (const auto& c : *found)
      if (!(c.sceneDistance <= 0.05)) __builtin_trap();
  }
  auto stored = gw::parseJsonBounded(part[0], "fuzz");
  if (stored) {
    const double d = gw::archive::signatureDistance(*stored, query);
    if (d != d) __builtin_trap();
  }
  return 0;
}

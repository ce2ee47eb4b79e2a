// Archive columns: the JSON and text a session archive holds (a file that was copied, edited by
// hand or written by another version). An archive in /dev/shm gets one session, one iteration and
// one operator decision at start; each input is cut at 0x01 bytes into the values of their
// columns (the session's scene, settings, outcome and final plan; the iteration's request, plan,
// findings and supervisor answer; the decision's before and after), written with SQL, then read
// back through Archive::sessions / session / iterations / operatorDecisions and through
// exportSlmDataset (which turns each archived iteration into a training pair: the scene and plan
// columns parsed, the supervisor template filled).
#include "archive/archive.h"
#include "archive/slm_dataset.h"
#include "archive/sqlite.h"
#include "fuzz_support.h"
#include "loop/template_prompts.h"

#include <memory>
#include <vector>

namespace {

struct ArchiveFixture {
  std::unique_ptr<gw::archive::Archive> archive;
  std::int64_t session = 0;
  gw::archive::SupervisorInputRenderer renderer;
};

ArchiveFixture& archiveFixture() {
  static ArchiveFixture f = [] {
    ArchiveFixture x;
    auto archive = gw::archive::Archive::open(gw::fuzz::scratchPath("archive.sqlite"));
    if (!archive) std::abort();
    x.archive = std::move(*archive);
    gw::archive::SessionInfo info;
    info.task = "put the mug on the box";
    info.sceneRef = "scene.json";
    info.scene = {{"objects", nlohmann::json::array()}};
    auto id = x.archive->beginSession(info);
    if (!id) std::abort();
    x.session = *id;
    gw::archive::IterationRow row;
    row.index = 1;
    row.prompt = "plan it";
    row.rawReply = "{}";
    if (!x.archive->addIteration(x.session, row)) std::abort();
    if (!x.archive->addOperatorDecision(x.session, {1, "edit", nullptr, nullptr, ""})) std::abort();
    // The harness's writes need no durability (the file is in /dev/shm and rewritten each input).
    if (!x.archive->database().exec("PRAGMA synchronous = OFF")) std::abort();
    auto renderer = gw::loop::templateSupervisorRenderer(GW_FUZZ_PROMPTS, {});
    if (!renderer) std::abort();
    x.renderer = *renderer;
    return x;
  }();
  return f;
}

std::vector<std::string> splitColumns(const std::string& text, std::size_t parts) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (out.size() + 1 < parts) {
    const auto at = text.find('\x01', from);
    if (at == std::string::npos) break;
    out.push_back(text.substr(from, at - from));
    from = at + 1;
  }
  out.push_back(text.substr(from));
  while (out.size() < parts) out.push_back("null");
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ArchiveFixture& f = archiveFixture();
  const auto v = splitColumns(std::string(reinterpret_cast<const char*>(data), size), 10);
  auto& db = f.archive->database();
  if (!db.exec("BEGIN")) std::abort();
  // The outcome column has a CHECK: a value it refuses leaves the column as it was.
  auto s = db.prepare("UPDATE sessions SET scene_json = ?, settings_json = ?, final_plan_json = ?,"
                      " outcome_reason = ? WHERE id = ?");
  if (!s) std::abort();
  s->bind(1, v[0]).bind(2, v[1]).bind(3, v[2]).bind(4, v[3]).bind(5, f.session);
  if (!s->run()) std::abort();
  auto i = db.prepare("UPDATE iterations SET request_json = ?, plan_json = ?, findings_json = ?,"
                      " supervisor_json = ? WHERE session_id = ?");
  if (!i) std::abort();
  i->bind(1, v[4]).bind(2, v[5]).bind(3, v[6]).bind(4, v[7]).bind(5, f.session);
  if (!i->run()) std::abort();
  auto d = db.prepare("UPDATE operator_decisions SET before_json = ?, after_json = ? WHERE session_id = ?");
  if (!d) std::abort();
  d->bind(1, v[8]).bind(2, v[9]).bind(3, f.session);
  if (!d->run()) std::abort();
  if (!db.exec("COMMIT")) std::abort();

  (void)f.archive->sessions();
  (void)f.archive->session(f.session);
  (void)f.archive->iterations(f.session);
  (void)f.archive->operatorDecisions(f.session);
  static const std::string out = gw::fuzz::scratchPath("dataset.jsonl");
  (void)gw::archive::exportSlmDataset(*f.archive, out, {}, f.renderer);
  return 0;
}

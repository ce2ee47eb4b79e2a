// Replay and record files (session.json: the recorded calls, each a request summary and the
// reply or error): loadSession, ReplayBackend::open and its calls (strict and not: the recorded
// replies come back for the request the harness sends, or the mismatch is an error), and
// RecordingBackend::create appending to the existing file, then recording one call behind it
// (the file is rewritten with the old calls and the new one). The readers take a path: the bytes
// go to a file in /dev/shm.
#include "fuzz_support.h"
#include "models/session.h"

namespace {

// The model behind the recording backend: answers every request with the same plan.
class FixedAnswer : public gw::models::ModelBackend {
 public:
  std::string name() const override { return "fixed"; }
  std::string model() const override { return "fixed-1"; }
  gw::Result<gw::models::ChatReply> chat(const gw::models::ChatRequest& request, const gw::models::CancelFlag*) override {
    gw::models::ChatReply reply;
    reply.backend = name();
    reply.model = model();
    reply.request = {{"user", request.user}};
    reply.raw = R"({"task_steps": []})";
    return reply;
  }
};

gw::models::ChatRequest replayRequest() {
  gw::models::ChatRequest r;
  r.system = "You plan robot tasks.";
  r.user = "put the mug on the box";
  r.responseSchema = {{"type", "object"}};
  r.schemaName = "plan";
  r.context = {{"task", "put the mug on the box"}};
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("session.json");
  static const gw::models::ChatRequest asked = replayRequest();
  gw::fuzz::writeFile(path, data, size);
  (void)gw::models::loadSession(path);
  for (bool strict : {true, false}) {
    auto replay = gw::models::ReplayBackend::open(path, {strict});
    if (!replay) continue;
    (void)(*replay)->model();
    for (int i = 0; i < 3 && (*replay)->remaining() > 0; ++i) (void)(*replay)->chat(asked);
    (void)(*replay)->mismatches();
  }
  auto recording = gw::models::RecordingBackend::create(std::make_unique<FixedAnswer>(), path, true);
  if (recording) (void)(*recording)->chat(asked);
  return 0;
}

// The workbench's session file (File > Open session, the crash recovery file):
// document::readSessionFile on the bytes as a file in /dev/shm (the size bound, the bounded
// parse, every field checked) and document::sessionFromJson on the parsed value, then the
// recorded dialogue through DialogueLog::applySessionJson as the workbench restores it.
// Properties of an accepted session: at least one input; a frame, when there is one, is >= 0;
// every marker correction's pixel is within 10^6; a stopped run has done 1..steps-1 of its
// plan's steps and names its target; the calibration is rigid.
#include "core/json_limits.h"
#include "document/dialogue_log.h"
#include "document/session_file.h"
#include "fuzz_support.h"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("session.json");
  gw::fuzz::writeFile(path, data, size);
  const auto fromFile = gw::document::readSessionFile(path);
  const auto parsed =
      gw::parseJsonBounded(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz", 256);
  if (!parsed) {
    if (fromFile) __builtin_trap();  // the file read parses what the bounded parse refuses
    return 0;
  }
  const auto s = gw::document::sessionFromJson(*parsed, "fuzz");
  if (s.ok() != fromFile.ok()) __builtin_trap();
  if (!s) return 0;
  if (s->inputs.empty()) __builtin_trap();
  if (s->frame && *s->frame < 0) __builtin_trap();
  for (const auto& c : s->corrections)
    if (std::abs(c.px.x) > 1000000 || std::abs(c.px.y) > 1000000) __builtin_trap();
  if (s->stoppedRun) {
    const auto plan = gw::plan::planFromJson(s->stoppedRun->plan, "fuzz");
    if (!plan || s->stoppedRun->stepsDone < 1 || s->stoppedRun->stepsDone >= plan->steps.size() ||
        s->stoppedRun->target.empty())
      __builtin_trap();
  }
  if (s->calibration) {
    const Eigen::Matrix3d R = s->calibration->correction.linear();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0) __builtin_trap();
  }
  if (!s->dialogue.is_null()) {
    gw::document::DialogueLog log;
    (void)log.applySessionJson(s->dialogue);
  }
  return 0;
}

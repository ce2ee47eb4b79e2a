// The evaluation's input files: a cell's truth.json (eval::loadTruth: objects with poses and
// points, places, goal, reference plan), a persona file (eval::loadPersona: the simulated
// operator's probabilities and information level) and a trial record in an evaluation folder
// (eval::summariseCampaign reads DIR/trials/*.json and checks each with checkTrialRecord). The
// same bytes go to all three, as files in /dev/shm.
#include "fuzz_support.h"
#include "eval/campaign.h"
#include "eval/persona.h"
#include "eval/truth.h"

#include <filesystem>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string truth = gw::fuzz::scratchPath("truth.json");
  static const std::string persona = gw::fuzz::scratchPath("persona.json");
  static const std::string campaign = [] {
    const std::string dir = gw::fuzz::scratchPath("campaign");
    std::filesystem::create_directories(dir + "/trials");
    return dir;
  }();
  static const std::string trial = campaign + "/trials/direct_task1_cell1.json";
  gw::fuzz::writeFile(truth, data, size);
  gw::fuzz::writeFile(persona, data, size);
  gw::fuzz::writeFile(trial, data, size);
  auto t = gw::eval::loadTruth(truth);
  if (t) (void)t->taskObjects();
  (void)gw::eval::loadPersona(persona);
  (void)gw::eval::summariseCampaign(campaign, "");
  return 0;
}

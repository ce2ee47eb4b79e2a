// `groundwork export-slm-dataset`: supervisor training pairs from the archive as JSON lines
// (instruction, input, output, error_types), plus augmented broken variants of accepted plans.
#include "archive/slm_dataset.h"
#include "core/json_limits.h"
#include "commands/cli.h"
#include "commands/commands.h"
#include "commands/plan_inputs.h"
#include "core/files.h"
#include "loop/template_prompts.h"

#include <QCommandLineParser>

#include <cstdio>

namespace gw::app {

int runExportSlmDataset(int argc, char** argv) {
  QCommandLineParser p;
  p.addOptions({
      {"archive", "The session archive to read (default: " +
                      QString::fromStdString(archive::defaultArchivePath()) + ").", "FILE"},
      {"out", "The JSON-lines file to write.", "FILE.jsonl"},
      {"augment", "Broken variants per accepted plan (default 0).", "N", "0"},
      {"seed", "Seed of the augmentation (default 1): the same seed, the same file.", "S", "1"},
      {"prompts", "Folder whose templates override the built-in prompts/.", "DIR"},
      {"verifier-settings", "Verifier settings JSON that labels the variants.", "FILE"},
  });
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Writes supervisor training pairs (the supervisor template's input "
                              "and output) from archived sessions, for LoRA fine-tuning."))
    return *code;
  if (!p.isSet("out")) return usage("--out is required");
  archive::DatasetOptions options;
  const auto augment = integer(p, "augment", 0, 1000);
  if (!augment) return usage(augment.error());
  options.augment = int(*augment);
  const auto seed = integer(p, "seed", 0, 0xffffffffLL);
  if (!seed) return usage(seed.error());
  options.seed = static_cast<decltype(options.seed)>(*seed);
  if (p.isSet("verifier-settings")) {
    auto parsed = readVerifierSettingsFile(opt(p, "verifier-settings"));
    if (!parsed) return fail(parsed.error());
    options.verifier = *parsed;
  }
  const std::string path = p.isSet("archive") ? opt(p, "archive") : archive::defaultArchivePath();
  if (auto st = checkReadableFile(path, 1ull << 40); !st) return fail(st.error());
  auto store = archive::Archive::open(path);
  if (!store) return fail(store.error());
  auto renderer = loop::templateSupervisorRenderer(opt(p, "prompts"), options.verifier);
  if (!renderer) return fail(renderer.error());
  auto stats = archive::exportSlmDataset(**store, opt(p, "out"), options, *renderer);
  if (!stats) return fail(stats.error());
  nlohmann::json summary = stats->toJson();
  summary["out"] = opt(p, "out");
  std::printf("%s\n", dumpLenient(summary, 2).c_str());
  return 0;
}

}  // namespace gw::app

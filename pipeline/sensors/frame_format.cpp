// The format registry: finds the format that takes a set of paths (see the header).
#include "sensors/frame_format.h"
#include "core/text.h"

#include <filesystem>

namespace gw::sensors {

std::string lowerExtension(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

Result<const FrameFormat*> FormatRegistry::find(const std::vector<std::string>& paths) const {
  if (paths.empty()) return makeError("nothing to open");
  for (const auto& f : formats_)
    if (f->supports(paths)) return f.get();
  for (const auto& f : formats_)
    if (auto why = f->refusal(paths); !why.empty()) return makeError(why);
  std::string list;
  for (std::size_t i = 0; i < formats_.size(); ++i)
    list += (i == 0 ? "" : i + 1 == formats_.size() ? " or " : ", ") + formats_[i]->description();
  const std::string what = paths.size() == 1 ? paths[0] : std::to_string(paths.size()) + " paths";
  return makeError(what + ": not " + list);
}

const FrameFormat* FormatRegistry::named(const std::string& name) const {
  for (const auto& f : formats_)
    if (f->name() == name) return f.get();
  return nullptr;
}

}  // namespace gw::sensors

// The recordings' FrameFormat (see the header).
#include "recordings/recording_format.h"

#include "recordings/recording.h"
#include "recordings/recording_source.h"

namespace gw::recordings {

bool RecordingFormat::supports(const std::vector<std::string>& paths) const {
  if (paths.size() != 1) return false;
  const std::string ext = sensors::lowerExtension(paths[0]);
  return ext == ".bag" || ext == ".mcap";
}

Result<sensors::OpenedFrames> RecordingFormat::open(const std::vector<std::string>& paths,
                                           const sensors::FormatOptions& options) const {
  auto recording = openRecording(paths[0]);
  if (!recording) return Error{recording.error()};
  std::shared_ptr<Recording> shared = std::move(*recording);
  auto source = RecordingSource::create(shared, options.topics);
  if (!source) return Error{source.error()};
  sensors::OpenedFrames in;
  for (const auto& t : shared->topics()) in.topics.push_back(t.info);
  in.chosen = (*source)->chosen();
  in.source = std::move(*source);
  return in;
}

}  // namespace gw::recordings

// MCAP recordings: records, chunks (none, zstd, lz4, their CRCs and declared sizes), and each
// message of each topic (the first three) through the decoders in the channel's encoding.
#include "fuzz_support.h"
#include "recordings/message_codecs.h"
#include "recordings/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("input.mcap");
  gw::fuzz::writeFile(path, data, size);
  auto mcap = gw::recordings::openMcap(path);
  if (!mcap) return 0;
  for (std::size_t t = 0; t < (*mcap)->topics().size(); ++t)
    for (std::size_t i = 0; i < 3 && i < (*mcap)->topics()[t].timesNs.size(); ++i) {
      auto bytes = (*mcap)->message(t, i);
      if (!bytes) continue;
      const std::string& encoding = (*mcap)->topics()[t].encoding;
      (void)gw::recordings::decodeImageMessage(encoding, false, *bytes, "fuzz");
      (void)gw::recordings::decodeCameraInfoMessage(encoding, *bytes, "fuzz");
      (void)gw::recordings::decodeCloudMessage(encoding, *bytes, "fuzz");
      (void)gw::recordings::decodeTransformsMessage(encoding, *bytes, "fuzz");
    }
  return 0;
}

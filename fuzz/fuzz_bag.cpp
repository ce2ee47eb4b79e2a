// ROS 1 bags: the record walk that bounds every declared length (bag_reader.cpp), rosbag's own
// reading behind it, and each message of each topic (the first three) through the ROS 1 decoders
// of its kind. rosbag reads from a path, so the bytes go to a file in /dev/shm.
#include "fuzz_support.h"
#include "recordings/message_codecs.h"
#include "recordings/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("input.bag");
  gw::fuzz::writeFile(path, data, size);
  auto bag = gw::recordings::openBag(path);
  if (!bag) return 0;
  for (std::size_t t = 0; t < (*bag)->topics().size(); ++t)
    for (std::size_t i = 0; i < 3 && i < (*bag)->topics()[t].timesNs.size(); ++i) {
      auto bytes = (*bag)->message(t, i);
      if (!bytes) continue;
      (void)gw::recordings::decodeImageMessage("ros1", false, *bytes, "fuzz");
      (void)gw::recordings::decodeImageMessage("ros1", true, *bytes, "fuzz");
      (void)gw::recordings::decodeCameraInfoMessage("ros1", *bytes, "fuzz");
      (void)gw::recordings::decodeCloudMessage("ros1", *bytes, "fuzz");
      (void)gw::recordings::decodeTransformsMessage("ros1", *bytes, "fuzz");
    }
  return 0;
}

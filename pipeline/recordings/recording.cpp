// Message kinds by type name, record names for errors, and the container chosen by extension.
#include "recordings/recording.h"

namespace gw::recordings {

MessageKind kindOfType(const std::string& type) {
  struct Known {
    const char* package;
    const char* name;
    MessageKind kind;
  };
  static const Known known[] = {
      {"sensor_msgs", "Image", MessageKind::Image},
      {"sensor_msgs", "CompressedImage", MessageKind::CompressedImage},
      {"sensor_msgs", "CameraInfo", MessageKind::CameraInfo},
      {"sensor_msgs", "PointCloud2", MessageKind::PointCloud2},
      {"tf2_msgs", "TFMessage", MessageKind::Transforms},
  };
  for (const auto& k : known) {
    const std::string package = k.package, name = k.name;
    if (type == package + "/" + name || type == package + "/msg/" + name) return k.kind;
  }
  return MessageKind::Other;
}

std::string Recording::recordName(std::size_t topic, std::size_t index) const {
  const auto& t = topics();
  const std::string name = topic < t.size() ? t[topic].info.topic : std::string("?");
  return path() + ": " + name + " message " + std::to_string(index);
}

Result<std::unique_ptr<Recording>> openRecording(const std::string& path) {
  const std::string ext = sensors::lowerExtension(path);
  if (ext == ".bag") return openBag(path);
  if (ext == ".mcap") return openMcap(path);
  return makeError(path + ": not a recording (.bag or .mcap)");
}

}  // namespace gw::recordings

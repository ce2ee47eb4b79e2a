// libgw_rosbag.so: rosbag_storage behind the table of bag_module.h.
#include "recordings/bag_module.h"

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <map>
#include <memory>

namespace {

using gw::recordings::BagIndex;

struct OpenBag {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  std::vector<std::vector<rosbag::MessageInstance>> messages;  // per topic of the index
};

void* open(const std::string& path, BagIndex& index, std::string& error) {
  auto b = std::make_unique<OpenBag>();
  try {
    b->bag.open(path, rosbag::bagmode::Read);
    b->view = std::make_unique<rosbag::View>(b->bag);
    std::map<std::string, std::size_t> byTopic;
    for (const rosbag::MessageInstance& m : *b->view) {
      auto [it, added] = byTopic.emplace(m.getTopic(), index.topics.size());
      if (added) {
        index.topics.push_back({m.getTopic(), m.getDataType(), {}});
        b->messages.emplace_back();
      }
      index.topics[it->second].timesNs.push_back(std::int64_t(m.getTime().toNSec()));
      b->messages[it->second].push_back(m);
    }
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
  return b.release();
}

void close(void* bag) { delete static_cast<OpenBag*>(bag); }

bool message(void* bag, std::size_t topic, std::size_t index, std::uint64_t maxBytes, std::string& bytes,
             std::string& error) {
  auto* b = static_cast<OpenBag*>(bag);
  if (topic >= b->messages.size() || index >= b->messages[topic].size()) {
    error = "no such message";
    return false;
  }
  const rosbag::MessageInstance& m = b->messages[topic][index];
  try {
    const std::uint32_t size = m.size();
    if (size > maxBytes) {  // a compressed chunk's message, longer than any chunk
      error = "declares " + std::to_string(size) + " bytes, more than any chunk of the bag holds (corrupt)";
      return false;
    }
    bytes.assign(size, '\0');
    ros::serialization::OStream stream(reinterpret_cast<std::uint8_t*>(bytes.data()), size);
    m.write(stream);
    return true;
  } catch (const std::exception& e) {
    error = "cannot be read (" + std::string(e.what()) + ")";
    return false;
  }
}

const gw::recordings::BagModule kModule = {gw::recordings::kBagModuleVersion, open, close, message};

}  // namespace

extern "C" __attribute__((visibility("default"))) const void* gw_rosbag_module() { return &kModule; }

// The ROS 1 bag module, libgw_rosbag.so (bag_module.cpp), loaded by the first bag opened
// (bag_reader.cpp, core/modules.h): Debian's rosbag_storage brings roscpp_serialization, rostime,
// class_loader, rospack, Boost and libpython3.11 with it, which no other command should load.
// bag_reader.cpp checks the bag's record structure itself before handing it to rosbag; this table
// is what it needs of rosbag after that: the index (every message's topic, type and time) and a
// message's serialized bytes. No exception crosses it: failures come back as text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gw::recordings {

struct BagIndex {
  struct Topic {
    std::string name, type;
    std::vector<std::int64_t> timesNs;  // every message's time, in the bag's order
  };
  std::vector<Topic> topics;  // in the order their first message comes
};

struct BagModule {
  int version;
  // The opened bag and its index, or nullptr and what rosbag said.
  void* (*open)(const std::string& path, BagIndex& index, std::string& error);
  void (*close)(void* bag);
  // Message `index` of topic `topic` (BagIndex's numbering); false and the reason ("declares N
  // bytes, more than any chunk of the bag holds (corrupt)", "cannot be read (...)").
  bool (*message)(void* bag, std::size_t topic, std::size_t index, std::uint64_t maxBytes, std::string& bytes,
                  std::string& error);
};
constexpr int kBagModuleVersion = 1;

}  // namespace gw::recordings

// Camera trajectories: the Redwood / Open3D .log reader, the TUM reader and loadTrajectory, which
// picks the format and matches TUM poses to frames by the frames' timestamp file names (the
// scene description's sequences call it). The readers take a path: the bytes go to a .log and a
// .txt file in /dev/shm.
#include "fuzz_support.h"
#include "sensors/trajectory.h"

#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string log = gw::fuzz::scratchPath("trajectory.log");
  static const std::string tum = gw::fuzz::scratchPath("trajectory.txt");
  // Frames named as TUM names them (matched by time) and as a plain numbered sequence (by order).
  static const std::vector<std::string> timed = {"rgb/1305031102.175304.png", "rgb/1305031102.211214.png",
                                                 "rgb/1305031102.243211.png"};
  static const std::vector<std::string> numbered = {"color/000000.jpg", "color/000001.jpg"};
  gw::fuzz::writeFile(log, data, size);
  gw::fuzz::writeFile(tum, data, size);
  (void)gw::sensors::loadTrajectoryLog(log);
  (void)gw::sensors::loadTumTrajectory(tum);
  (void)gw::sensors::loadTrajectory(log, numbered);
  (void)gw::sensors::loadTrajectory(tum, timed);
  return 0;
}

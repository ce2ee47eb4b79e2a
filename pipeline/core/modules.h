// Groundwork's own modules, loaded on first use with dlopen (docs/architecture.md, "Start-up"): a
// library that only some runs need (OpenCV's dnn for an ONNX segmenter, rosbag_storage for a ROS 1
// bag, imgcodecs for a JPEG) sits behind a small function table in a module of its own, so that a
// command that does not use it does not load it and everything it drags in. A module is looked for
// in P/lib/groundwork/ beside the running executable's P/bin/ (the installed tree), then at the
// path the build gave (the module in the build folder).
#pragma once

#include <string>

namespace gw::modules {

// The function table of module `fileName` ("libgw_rosbag.so"): the result of its extern "C"
// function `entry`, checked to start with `version` (the first int of every table). nullptr when
// no candidate loads or none is of this version; `error` then says where it looked and why.
const void* load(const std::string& fileName, const std::string& buildPath, const char* entry, int version,
                 std::string& error);

}  // namespace gw::modules

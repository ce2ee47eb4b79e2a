// Loading each object's surface points into a scene: from its object_points file (perceive's
// objects_base.pcd, by label) or, without one, the cloud's points inside each object's extent
// above the table. loadScene does it; a reader that parses scene.json itself (the approval unit,
// which reads the file once to hash it) calls it after attaching the cloud.
#pragma once

#include "core/result.h"
#include "plan/scene.h"

namespace gw::plan {

Status loadObjectPoints(Scene& scene, const std::string& what);

}  // namespace gw::plan

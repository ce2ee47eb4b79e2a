// The scene facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/scene_facet.h"

#include "session/workbench.h"

namespace gw::ui {

std::shared_ptr<const document::SceneState> SceneFacet::current() const { return wb_.scene_; }
bool SceneFacet::baseIsCamera() const { return wb_.baseIsCamera(); }
Status SceneFacet::moveMarker(int objectIndex, QPoint pixel) { return wb_.moveMarker(objectIndex, pixel); }
Status SceneFacet::applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label) {
  return wb_.applyCameraToBase(cameraToBase, label);
}

Status SceneFacet::renameObject(int objectIndex, const QString& name, bool fragile) {
  return wb_.renameObject(objectIndex, name, fragile);
}

}  // namespace gw::ui

// The Workbench's scene facet: each method forwards to the Workbench that owns the facet, where
// the work and its state live (workbench_edits.cpp).
#include "session/scene_facet.h"

#include "session/workbench.h"

namespace gw::ui {

std::shared_ptr<const document::SceneState> WorkbenchSceneFacet::current() const { return wb_.scene_; }
bool WorkbenchSceneFacet::baseIsCamera() const { return wb_.baseIsCamera(); }
Status WorkbenchSceneFacet::moveMarker(int objectIndex, QPoint pixel) { return wb_.moveMarker(objectIndex, pixel); }
Status WorkbenchSceneFacet::applyCameraToBase(const Eigen::Isometry3d& cameraToBase, const QString& label) {
  return wb_.applyCameraToBase(cameraToBase, label);
}
Status WorkbenchSceneFacet::renameObject(int objectIndex, const QString& name, bool fragile) {
  return wb_.renameObject(objectIndex, name, fragile);
}

}  // namespace gw::ui

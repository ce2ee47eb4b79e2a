// The VTK actors the 3D view's scene is made of (scene3d/offscreen_scene.h holds and places them):
// lines, boxes and spheres, the cloud coloured by RGB, confidence or height, the gripper glyph of a
// waypoint, the workspace box, a step's swept volume, and the arm's parts, each an actor on one of
// three unit shapes that its matrix places and sizes.
#pragma once

#include "document/scene_geometry.h"
#include "segmentation/segmentation.h"

#include <Eigen/Geometry>
#include <vtkActor.h>
#include <vtkAlgorithm.h>
#include <vtkMatrix4x4.h>
#include <vtkPolyDataMapper.h>
#include <vtkSmartPointer.h>

#include <utility>
#include <vector>

namespace gw::ui::scene_actors {

vtkSmartPointer<vtkActor> actorFor(vtkAlgorithm* source, double r, double g, double b);
vtkSmartPointer<vtkActor> sphere(const Eigen::Vector3d& at, double radius, double r, double g, double b);
vtkSmartPointer<vtkActor> box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double r, double g, double b);
vtkSmartPointer<vtkActor> line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double g, double bl,
                               float width);
vtkSmartPointer<vtkActor> cloudActor(const document::CloudPoints& cloud, document::CloudColoring coloring);
std::vector<vtkSmartPointer<vtkActor>> gripper(const Eigen::Vector3d& at, bool closed, bool flagged, bool reached);
vtkSmartPointer<vtkActor> workspaceBox(const segmentation::WorkspaceBox& w);
vtkSmartPointer<vtkActor> sweptVolume(const document::Waypoint& w);

// Unit shapes shared by every part of the arm: a part is one actor whose matrix places and sizes
// its shape, so moving the arm only rewrites matrices.
struct UnitShapes {
  vtkSmartPointer<vtkPolyDataMapper> cylinder = vtkSmartPointer<vtkPolyDataMapper>::New();
  vtkSmartPointer<vtkPolyDataMapper> sphere = vtkSmartPointer<vtkPolyDataMapper>::New();
  vtkSmartPointer<vtkPolyDataMapper> box = vtkSmartPointer<vtkPolyDataMapper>::New();

  UnitShapes();

  vtkPolyDataMapper* mapper(document::ArmSegment::Shape shape) const;
};

void colourPart(vtkActor* actor, document::ArmSegment::Part part);
// The part's matrix: its unit shape moved and sized to the segment.
void placePart(const document::ArmSegment& s, vtkMatrix4x4* m);

// What the arm's parts are (part and shape each): while it stays the same, the actors are reused.
using ArmLayout = std::vector<std::pair<document::ArmSegment::Part, document::ArmSegment::Shape>>;

}  // namespace gw::ui::scene_actors

#include "scene3d/scene_actors.h"

#include "plan/gripper.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCubeSource.h>
#include <vtkCylinderSource.h>
#include <vtkDiskSource.h>
#include <vtkLineSource.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>

namespace gw::ui::scene_actors {

vtkSmartPointer<vtkActor> actorFor(vtkAlgorithm* source, double r, double g, double b) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputConnection(source->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  return actor;
}

vtkSmartPointer<vtkActor> sphere(const Eigen::Vector3d& at, double radius, double r, double g, double b) {
  vtkNew<vtkSphereSource> s;
  s->SetCenter(at.x(), at.y(), at.z());
  s->SetRadius(radius);
  s->SetThetaResolution(20);
  s->SetPhiResolution(14);
  return actorFor(s, r, g, b);
}

vtkSmartPointer<vtkActor> box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double r, double g,
                              double b) {
  vtkNew<vtkCubeSource> c;
  c->SetCenter(centre.x(), centre.y(), centre.z());
  c->SetXLength(size.x());
  c->SetYLength(size.y());
  c->SetZLength(size.z());
  return actorFor(c, r, g, b);
}

vtkSmartPointer<vtkActor> line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, double g, double bl,
                               float width) {
  vtkNew<vtkLineSource> l;
  l->SetPoint1(a.x(), a.y(), a.z());
  l->SetPoint2(b.x(), b.y(), b.z());
  auto actor = actorFor(l, r, g, bl);
  actor->GetProperty()->SetLineWidth(width);
  actor->GetProperty()->LightingOff();
  return actor;
}

vtkSmartPointer<vtkActor> cloudActor(const document::CloudPoints& cloud, document::CloudColoring coloring) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(cloud.base.size()));
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(static_cast<vtkIdType>(cloud.base.size()));
  for (std::size_t i = 0; i < cloud.base.size(); ++i) {
    const auto id = static_cast<vtkIdType>(i);
    points->SetPoint(id, cloud.base[i].x(), cloud.base[i].y(), cloud.base[i].z());
    verts->InsertNextCell(1, &id);
    const auto c = document::pointColour(cloud, i, coloring);
    colours->SetTypedTuple(id, c.data());
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(colours);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(2);
  actor->GetProperty()->LightingOff();
  return actor;
}

// An open or closed two-finger gripper standing on the target, fingers pointing down; grey and
// translucent where the robot never gets (an earlier step stops it).
std::vector<vtkSmartPointer<vtkActor>> gripper(const Eigen::Vector3d& at, bool closed, bool flagged, bool reached) {
  const double gap = closed ? 0.014 : 0.05, finger = 0.035, t = 0.007;
  double r = flagged ? 0.95 : closed ? 1.0 : 0.55, g = flagged ? 0.2 : closed ? 0.6 : 0.9,
         b = flagged ? 0.2 : closed ? 0.1 : 0.45;
  if (!reached) r = g = b = 0.6;
  std::vector<vtkSmartPointer<vtkActor>> parts;
  for (double side : {-1.0, 1.0})
    parts.push_back(box(at + Eigen::Vector3d(side * (gap + t) / 2, 0, finger / 2), {t, t, finger}, r, g, b));
  parts.push_back(box(at + Eigen::Vector3d(0, 0, finger + t / 2), {gap + 2 * t, t, t}, r, g, b));
  parts.push_back(line(at + Eigen::Vector3d(0, 0, finger + t), at + Eigen::Vector3d(0, 0, finger + 0.03), r, g, b, 2));
  if (!reached)
    for (auto& p : parts) p->GetProperty()->SetOpacity(0.45);
  return parts;
}

// The segmenter's workspace as an amber wireframe box.
vtkSmartPointer<vtkActor> workspaceBox(const segmentation::WorkspaceBox& w) {
  auto actor = box((w.min + w.max) / 2, w.max - w.min, 1.0, 0.72, 0.2);
  actor->GetProperty()->SetRepresentationToWireframe();
  actor->GetProperty()->SetLineWidth(2);
  actor->GetProperty()->LightingOff();
  return actor;
}

// The hand's swept volume along a colliding motion: the palm and finger boxes of
// plan/gripper.h at every pose, translucent red, one actor.
vtkSmartPointer<vtkActor> sweptVolume(const document::Waypoint& w) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> quads;
  static constexpr int kFaces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  const auto fingers = plan::gripper::fingers(w.opening);
  for (const auto& tool : w.swept)
    for (const auto& part : {plan::gripper::palm(), fingers[0], fingers[1]}) {
      const vtkIdType first = points->GetNumberOfPoints();
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner =
            tool * (part.centre + Eigen::Vector3d((c & 1) ? part.half.x() : -part.half.x(),
                                                  (c & 2) ? part.half.y() : -part.half.y(),
                                                  (c & 4) ? part.half.z() : -part.half.z()));
        points->InsertNextPoint(corner.x(), corner.y(), corner.z());
      }
      for (const auto& f : kFaces) {
        const vtkIdType ids[4] = {first + f[0], first + f[1], first + f[2], first + f[3]};
        quads->InsertNextCell(4, ids);
      }
    }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(quads);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1.0, 0.15, 0.15);
  actor->GetProperty()->SetOpacity(0.18);
  actor->GetProperty()->LightingOff();
  return actor;
}


void colourPart(vtkActor* actor, document::ArmSegment::Part part) {
  vtkProperty* p = actor->GetProperty();
  switch (part) {
    case document::ArmSegment::Part::Link: p->SetColor(0.74, 0.76, 0.8); break;
    case document::ArmSegment::Part::Joint: p->SetColor(0.36, 0.38, 0.43); break;
    case document::ArmSegment::Part::Palm: p->SetColor(0.55, 0.57, 0.62); break;
    case document::ArmSegment::Part::Finger: p->SetColor(0.93, 0.93, 0.95); break;
    case document::ArmSegment::Part::Held: p->SetColor(1.0, 0.55, 0.1); break;
  }
  p->SetSpecular(0.25);
  p->SetSpecularPower(20);
}

void placePart(const document::ArmSegment& s, vtkMatrix4x4* m) {
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (s.shape == document::ArmSegment::Shape::Cylinder) {
    const Eigen::Vector3d axis = s.to - s.from;
    a.translate((s.from + s.to) / 2);
    a.rotate(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), axis));
    a.scale(Eigen::Vector3d(s.radius, axis.norm(), s.radius));
  } else if (s.shape == document::ArmSegment::Shape::Sphere) {
    a.translate(s.from);
    a.scale(s.radius);
  } else {
    a = Eigen::Affine3d(s.pose.matrix());
    a.scale(s.size);
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m->SetElement(i, j, a(i, j));
}



UnitShapes::UnitShapes() {
  vtkNew<vtkCylinderSource> c;  // along y from -0.5 to 0.5, radius 1
  c->SetRadius(1);
  c->SetHeight(1);
  c->SetResolution(24);
  c->Update();
  cylinder->SetInputData(c->GetOutput());
  vtkNew<vtkSphereSource> s;
  s->SetRadius(1);
  s->SetThetaResolution(20);
  s->SetPhiResolution(14);
  s->Update();
  sphere->SetInputData(s->GetOutput());
  vtkNew<vtkCubeSource> b;  // unit edges about the origin
  b->Update();
  box->SetInputData(b->GetOutput());
}

vtkPolyDataMapper* UnitShapes::mapper(document::ArmSegment::Shape shape) const {
  return shape == document::ArmSegment::Shape::Cylinder ? cylinder : shape == document::ArmSegment::Shape::Sphere ? sphere : box;
}

}  // namespace gw::ui::scene_actors

#include "scene3d/offscreen_scene.h"

#include "scene3d/scene_actors.h"

#include <vtkActor.h>
#include <vtkAssembly.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCubeSource.h>
#include <vtkCylinderSource.h>
#include <vtkDiskSource.h>
#include <vtkLineSource.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointPicker.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProp3DCollection.h>
#include <vtkPropCollection.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace gw::ui {

using namespace scene_actors;

struct OffscreenScene::Impl {
  std::shared_ptr<void> display;  // first member: closed after the window is gone
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkPointPicker> picker;
  vtkSmartPointer<vtkActor> cloud, highlight, picked;
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d(0.4, 0, 0.1);
  double depth = 1.0;
  double workspace[6] = {0, 1, -0.5, 0.5, 0, 0.5};  // what a reset frames: cloud, markers, path, base
  bool hasCloud = false;
  bool fitPending = false, fitOnResize = false;  // see resetCamera
  std::vector<Eigen::Vector3d> frameCloud, frameMust;  // what fitFramedBox frames
  std::vector<Eigen::Vector3d> armPoints;  // the shown arm's joints and tip, framed too
  Eigen::Vector3d cloudLo = Eigen::Vector3d::Zero(), cloudHi = Eigen::Vector3d::Zero();  // 2nd-98th percentiles
  vtkSmartPointer<vtkActor> segmenterBox;  // the segmenter's workspace, when it used one
  int width = 0, height = 0;
  int cloudBuilds = 0;

  UnitShapes units;
  vtkNew<vtkAssembly> arm;  // in the renderer while armShown
  bool armShown = false;
  std::vector<vtkSmartPointer<vtkActor>> armParts;
  ArmLayout armLayout;  // what armParts draw, to reuse them while it stays the same
  std::vector<document::Waypoint> path;
  std::optional<std::size_t> currentStep;
  std::vector<vtkSmartPointer<vtkActor>> stepMarker;

  void setMarker(vtkSmartPointer<vtkActor>& slot, const std::optional<Eigen::Vector3d>& p, double r, double g,
                 double b) {
    if (slot) renderer->RemoveActor(slot);
    slot = nullptr;
    if (!p || !p->allFinite()) return;
    slot = sphere(*p, 0.02, r, g, b);
    slot->GetProperty()->SetOpacity(0.55);
    renderer->AddActor(slot);
  }
};

std::unique_ptr<OffscreenScene> OffscreenScene::create() {
  auto display = openRenderDisplay();
  if (!display) return nullptr;
  return std::make_unique<OffscreenScene>(std::move(display));
}

OffscreenScene::OffscreenScene(std::shared_ptr<void> display) : impl_(std::make_unique<Impl>()) {
  impl_->display = std::move(display);
  impl_->window->SetDisplayId(impl_->display.get());  // VTK then never opens (or closes) one itself
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetMultiSamples(0);
  impl_->window->AddRenderer(impl_->renderer);
  impl_->renderer->SetBackground(0.11, 0.12, 0.14);
  impl_->renderer->SetBackground2(0.25, 0.27, 0.31);
  impl_->renderer->GradientBackgroundOn();
  impl_->picker->SetTolerance(0.01);
  impl_->picker->PickFromListOn();
  resetCamera();
}

OffscreenScene::~OffscreenScene() {
  impl_->window->Finalize();  // its GLX context and drawable go while the connection is open
}

void OffscreenScene::setGeometry(const document::SceneGeometry& g, document::CloudColoring coloring, bool reset,
                                 const Eigen::Isometry3d& cameraToBase) {
  Impl& d = *impl_;
  d.renderer->RemoveAllViewProps();
  d.picker->InitializePickList();
  d.highlight = d.picked = nullptr;
  d.cloud = cloudActor(g.cloud, coloring);
  ++d.cloudBuilds;
  d.renderer->AddActor(d.cloud);
  d.picker->AddPickList(d.cloud);
  d.hasCloud = !g.cloud.base.empty();
  d.cameraToBase = cameraToBase;
  if (d.hasCloud) {
    std::vector<float> xs, ys, zs;
    for (const auto& p : g.cloud.base) xs.push_back(p.x()), ys.push_back(p.y()), zs.push_back(p.z());
    auto quantile = [](std::vector<float>& v, double q) {
      const auto k = static_cast<std::ptrdiff_t>(std::lround(q * static_cast<double>(v.size() - 1)));
      std::nth_element(v.begin(), v.begin() + k, v.end());
      return static_cast<double>(v[static_cast<std::size_t>(k)]);
    };
    d.centre = {quantile(xs, 0.5), quantile(ys, 0.5), quantile(zs, 0.5)};
    // The cloud's extent without its few stray points far off, for the reset to frame.
    d.cloudLo = {quantile(xs, 0.02), quantile(ys, 0.02), quantile(zs, 0.02)};
    d.cloudHi = {quantile(xs, 0.98), quantile(ys, 0.98), quantile(zs, 0.98)};
    d.depth = std::max(0.2, (d.centre - cameraToBase.translation()).norm());
  }
  setWorkspace(g);
  d.segmenterBox = g.workspace ? workspaceBox(*g.workspace) : nullptr;
  if (d.segmenterBox) d.renderer->AddActor(d.segmenterBox);
  const double axis = 0.2;
  d.renderer->AddActor(line({0, 0, 0}, {axis, 0, 0}, 0.9, 0.2, 0.2, 4));
  d.renderer->AddActor(line({0, 0, 0}, {0, axis, 0}, 0.2, 0.85, 0.2, 4));
  d.renderer->AddActor(line({0, 0, 0}, {0, 0, axis}, 0.25, 0.45, 1.0, 4));
  for (const auto& m : g.markers)
    d.renderer->AddActor(sphere(m.position, 0.012, 0.9, m.corrected ? 0.55 : 0.1, 0.1));
  std::optional<Eigen::Vector3d> previous = g.start;
  for (const auto& w : g.path) {
    if (previous)
      d.renderer->AddActor(!w.reached  ? line(*previous, w.position, 0.55, 0.55, 0.58, 1.5f)
                           : w.flagged ? line(*previous, w.position, 1.0, 0.15, 0.15, 5)
                                       : line(*previous, w.position, 0.3, 0.85, 1.0, 3));
    for (auto& part : gripper(w.position, w.gripperClosed, w.flagged, w.reached)) d.renderer->AddActor(part);
    if (!w.swept.empty()) d.renderer->AddActor(sweptVolume(w));
    previous = w.position;
  }
  d.path = g.path;
  if (d.armShown) d.renderer->AddViewProp(d.arm);
  placeStepMarker();
  if (reset) resetCamera();
}

// The cloud (without its few stray points), the markers and the path (and the base origin when it
// is near them), padded; without any, a box around the origin.
void OffscreenScene::setWorkspace(const document::SceneGeometry& g) {
  Impl& d = *impl_;
  std::vector<Eigen::Vector3d> points;
  if (d.hasCloud) points.insert(points.end(), {d.cloudLo, d.cloudHi});
  for (const auto& m : g.markers) points.push_back(m.position);
  for (const auto& w : g.path) points.push_back(w.position);
  double pad = 0.05;
  if (points.empty()) {
    points.push_back(d.centre);
    pad = 0.35;
  }
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (((lo + hi) / 2).norm() < 1.5) {  // the base axes belong in the picture
    lo = lo.cwiseMin(Eigen::Vector3d::Zero());
    hi = hi.cwiseMax(Eigen::Vector3d::Zero());
  }
  for (int a = 0; a < 3; ++a) {
    d.workspace[2 * a] = lo[a] - pad;
    d.workspace[2 * a + 1] = hi[a] + pad;
  }
  d.centre = (lo + hi) / 2;
  d.frameCloud.clear();
  d.frameMust.clear();
  const std::size_t step = std::max<std::size_t>(1, g.cloud.base.size() / 3000);
  for (std::size_t i = 0; i < g.cloud.base.size(); i += step) d.frameCloud.push_back(g.cloud.base[i].cast<double>());
  for (const auto& m : g.markers) d.frameMust.push_back(m.position);
  for (const auto& w : g.path) {
    d.frameMust.push_back(w.position);
    d.frameMust.push_back(w.position + Eigen::Vector3d(0, 0, 0.07));  // the gripper glyph's top
  }
  if (lo.cwiseMin(Eigen::Vector3d::Zero()) == lo && hi.cwiseMax(Eigen::Vector3d::Zero()) == hi)
    d.frameMust.push_back(Eigen::Vector3d::Zero());  // the base, when the box took it in
}

void OffscreenScene::setHighlight(std::optional<Eigen::Vector3d> p) { impl_->setMarker(impl_->highlight, p, 1, 0.92, 0.23); }
void OffscreenScene::setPicked(std::optional<Eigen::Vector3d> p) { impl_->setMarker(impl_->picked, p, 1, 1, 1); }

void OffscreenScene::setArm(const std::optional<document::ArmGlyph>& arm) {
  Impl& d = *impl_;
  const std::vector<document::ArmSegment> segments = arm ? document::armSegments(*arm) : std::vector<document::ArmSegment>{};
  if (segments.empty()) {
    if (d.armShown) d.renderer->RemoveViewProp(d.arm);
    d.armShown = false;
    return;
  }
  d.armPoints.clear();
  for (const auto& s : segments) {
    d.armPoints.push_back(s.shape == document::ArmSegment::Shape::Box ? s.pose.translation() : s.from);
    if (s.shape == document::ArmSegment::Shape::Cylinder) d.armPoints.push_back(s.to);
  }
  ArmLayout layout;
  for (const auto& s : segments) layout.emplace_back(s.part, s.shape);
  if (layout != d.armLayout) {  // a part came or went (an object was grasped): new actors
    for (auto& a : d.armParts) d.arm->RemovePart(a);
    d.armParts.clear();
    for (const auto& s : segments) {
      auto actor = vtkSmartPointer<vtkActor>::New();
      actor->SetMapper(d.units.mapper(s.shape));
      colourPart(actor, s.part);
      vtkNew<vtkMatrix4x4> m;
      actor->SetUserMatrix(m);
      d.arm->AddPart(actor);
      d.armParts.push_back(actor);
    }
    d.armLayout = std::move(layout);
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    placePart(segments[i], d.armParts[i]->GetUserMatrix());
    d.armParts[i]->Modified();
  }
  d.arm->Modified();  // the group rebuilds its paths to the moved parts
  if (!d.armShown) d.renderer->AddViewProp(d.arm);
  // The arm coming into a view nobody moved since its reset: framed in at the next picture.
  if (!d.armShown && d.fitOnResize) d.fitPending = true;
  d.armShown = true;
}

void OffscreenScene::setCurrentStep(std::optional<std::size_t> row) {
  impl_->currentStep = row;
  placeStepMarker();
}

// A translucent yellow sphere with a flat ring about it, larger than the path's glyphs.
void OffscreenScene::placeStepMarker() {
  Impl& d = *impl_;
  for (auto& a : d.stepMarker) d.renderer->RemoveActor(a);
  d.stepMarker.clear();
  if (!d.currentStep) return;
  const document::Waypoint* at = nullptr;
  for (const auto& w : d.path)
    if (w.row <= *d.currentStep && (!at || w.row >= at->row)) at = &w;
  if (!at || !at->position.allFinite()) return;
  auto glow = sphere(at->position, 0.03, 1, 0.92, 0.23);
  glow->GetProperty()->SetOpacity(0.35);
  vtkNew<vtkDiskSource> disk;  // in its z = 0 plane: level with the table
  disk->SetInnerRadius(0.036);
  disk->SetOuterRadius(0.048);
  disk->SetCircumferentialResolution(48);
  auto ring = actorFor(disk, 1, 0.92, 0.23);
  ring->SetPosition(at->position.x(), at->position.y(), at->position.z());
  ring->GetProperty()->LightingOff();
  d.stepMarker = {glow, ring};
  for (auto& a : d.stepMarker) d.renderer->AddActor(a);
}

SceneCounts OffscreenScene::counts() const {
  const Impl& d = *impl_;
  SceneCounts c;
  c.props = d.renderer->GetViewProps()->GetNumberOfItems();
  c.armParts = d.arm->GetParts()->GetNumberOfItems();
  c.cloudBuilds = d.cloudBuilds;
  return c;
}

CameraPose OffscreenScene::camera() const {
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  CameraPose pose;
  cam->GetPosition(pose.position.data());
  cam->GetFocalPoint(pose.focalPoint.data());
  cam->GetViewUp(pose.viewUp.data());
  return pose;
}

QImage OffscreenScene::render(int width, int height) {
  Impl& d = *impl_;
  width = std::clamp(width, 16, 4096);
  height = std::clamp(height, 16, 4096);
  const bool resized = width != d.width || height != d.height;
  d.width = width;
  d.height = height;
  d.window->SetSize(width, height);
  if (d.fitPending || (resized && d.fitOnResize)) fitFramedBox();
  d.fitPending = false;
  d.renderer->ResetCameraClippingRange();
  d.window->Render();
  vtkNew<vtkUnsignedCharArray> pixels;
  QImage out(width, height, QImage::Format_RGB32);
  if (!d.window->GetRGBACharPixelData(0, 0, width - 1, height - 1, 0, pixels) ||
      pixels->GetNumberOfTuples() != static_cast<vtkIdType>(width) * height) {
    out.fill(Qt::black);
    return out;
  }
  const unsigned char* src = pixels->GetPointer(0);
  for (int y = 0; y < height; ++y) {  // VTK's rows run bottom-up
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(height - 1 - y));
    const unsigned char* row = src + static_cast<std::size_t>(y) * width * 4;
    for (int x = 0; x < width; ++x) line[x] = qRgb(row[4 * x], row[4 * x + 1], row[4 * x + 2]);
  }
  return out;
}

std::string OffscreenScene::rendererName() const {
  Impl& d = *impl_;
  if (d.width <= 0) return {};
  const char* report = d.window->ReportCapabilities();
  const std::string text = report ? report : "";
  const std::string key = "OpenGL renderer string:";
  const auto at = text.find(key);
  if (at == std::string::npos) return {};
  auto begin = text.find_first_not_of(' ', at + key.size());
  const auto end = text.find('\n', at);
  if (begin == std::string::npos || begin > end) return {};
  return text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

std::optional<QPointF> OffscreenScene::project(const Eigen::Vector3d& p) const {
  Impl& d = *impl_;
  if (d.width <= 0 || !p.allFinite()) return std::nullopt;
  vtkCamera* cam = d.renderer->GetActiveCamera();
  double pos[3], dir[3];
  cam->GetPosition(pos);
  cam->GetDirectionOfProjection(dir);
  if ((p.x() - pos[0]) * dir[0] + (p.y() - pos[1]) * dir[1] + (p.z() - pos[2]) * dir[2] <= 0) return std::nullopt;
  d.renderer->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  d.renderer->WorldToDisplay();
  double disp[3];
  d.renderer->GetDisplayPoint(disp);
  const QPointF at(disp[0], d.height - 1 - disp[1]);
  if (at.x() < 0 || at.y() < 0 || at.x() >= d.width || at.y() >= d.height) return std::nullopt;
  return at;
}

std::optional<Eigen::Vector3d> OffscreenScene::pick(QPointF at) {
  Impl& d = *impl_;
  if (d.width <= 0 || !d.hasCloud) return std::nullopt;
  if (!d.picker->Pick(at.x(), d.height - 1 - at.y(), 0, d.renderer) || d.picker->GetPointId() < 0)
    return std::nullopt;
  double p[3];
  d.picker->GetDataSet()->GetPoint(d.picker->GetPointId(), p);
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

void OffscreenScene::orbit(double dx, double dy) {
  impl_->fitOnResize = impl_->fitPending = false;
  vtkCamera* cam = impl_->renderer->GetActiveCamera();
  cam->Azimuth(dx);
  cam->Elevation(std::clamp(dy, -80.0, 80.0));
  cam->OrthogonalizeViewUp();
}

void OffscreenScene::pan(double dxPx, double dyPx) {
  impl_->fitOnResize = impl_->fitPending = false;
  Impl& d = *impl_;
  vtkCamera* cam = d.renderer->GetActiveCamera();
  double pos[3], focal[3], up[3], dir[3];
  cam->GetPosition(pos);
  cam->GetFocalPoint(focal);
  cam->GetViewUp(up);
  cam->GetDirectionOfProjection(dir);
  const Eigen::Vector3d u(up[0], up[1], up[2]), f(dir[0], dir[1], dir[2]);
  const Eigen::Vector3d right = f.cross(u).normalized();
  const double dist = cam->GetDistance();
  const double perPx = 2 * dist * std::tan(cam->GetViewAngle() * 3.14159265358979323846 / 360) / std::max(1, d.height);
  const Eigen::Vector3d shift = (-dxPx * right + dyPx * u) * perPx;
  cam->SetPosition(pos[0] + shift.x(), pos[1] + shift.y(), pos[2] + shift.z());
  cam->SetFocalPoint(focal[0] + shift.x(), focal[1] + shift.y(), focal[2] + shift.z());
}

void OffscreenScene::zoom(double factor) {
  impl_->fitOnResize = impl_->fitPending = false;
  if (factor > 0 && std::isfinite(factor)) impl_->renderer->GetActiveCamera()->Dolly(std::clamp(factor, 0.1, 10.0));
}

// Looking the way the sensor looked, from a little lower so that heights read, and framed so that
// the cloud, the base axes and the path all show.
void OffscreenScene::resetCamera() {
  Impl& d = *impl_;
  vtkCamera* cam = d.renderer->GetActiveCamera();
  cam->SetViewAngle(40);
  if (!d.hasCloud) {
    cam->SetPosition(1.4, -1.2, 1.1);
    cam->SetFocalPoint(0.4, 0, 0.1);
    cam->SetViewUp(0, 0, 1);
  } else {
    const Eigen::Vector3d sensor = d.cameraToBase.translation();
    Eigen::Vector3d back = sensor - d.centre;
    if (back.norm() < 1e-6) back = Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d position = d.centre + back.normalized() * d.depth;
    const Eigen::Vector3d up = d.cameraToBase.linear() * Eigen::Vector3d(0, -1, 0);
    cam->SetFocalPoint(d.centre.x(), d.centre.y(), d.centre.z());
    cam->SetPosition(position.x(), position.y(), position.z());
    cam->SetViewUp(up.x(), up.y(), up.z());
    cam->OrthogonalizeViewUp();
    cam->Elevation(-20);
    cam->OrthogonalizeViewUp();
  }
  d.renderer->ResetCamera(d.workspace);  // keeps the direction, fits the distance
  cam->Dolly(1.2);  // the fit is to the box's bounding sphere: closer fills the view
  d.fitPending = true;  // tightened at the next picture, whose size it needs
  d.fitOnResize = true;  // and again when the picture changes size, until the operator moves it
}

// Pans and moves the camera along its view direction until what a reset frames fills about 90 %
// of the picture's width or height: the cloud's points (all but the 2 % at each edge, so that a few
// stray points far off do not shrink it) and every marker, waypoint and the base when it belongs.
// The bounding-sphere fit before it leaves a small cloud in a large view. Needs the picture's size,
// so it runs at the next picture.
void OffscreenScene::fitFramedBox() {
  Impl& d = *impl_;
  if (d.width <= 0 || d.height <= 0 || (d.frameCloud.empty() && d.frameMust.empty())) return;
  vtkCamera* cam = d.renderer->GetActiveCamera();
  const double aspect = static_cast<double>(d.width) / d.height;
  std::vector<double> xs, ys;
  for (int round = 0; round < 14; ++round) {
    vtkMatrix4x4* m = cam->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
    auto ndc = [m](const Eigen::Vector3d& p, double& x, double& y) {
      const double in[4] = {p.x(), p.y(), p.z(), 1};
      double out[4];
      m->MultiplyPoint(in, out);
      if (out[3] <= 1e-9) return false;
      x = out[0] / out[3], y = out[1] / out[3];
      return true;
    };
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    bool behind = false;
    xs.clear();
    ys.clear();
    for (const auto& p : d.frameCloud) {
      double x = 0, y = 0;
      if (!ndc(p, x, y)) continue;  // behind the camera: the others decide
      xs.push_back(x), ys.push_back(y);
    }
    if (!xs.empty()) {
      auto at = [](std::vector<double>& v, double q) {
        const auto k = static_cast<std::ptrdiff_t>(std::lround(q * static_cast<double>(v.size() - 1)));
        std::nth_element(v.begin(), v.begin() + k, v.end());
        return v[static_cast<std::size_t>(k)];
      };
      x0 = at(xs, 0.02), x1 = at(xs, 0.98), y0 = at(ys, 0.02), y1 = at(ys, 0.98);
    }
    for (const auto& p : d.armShown ? d.armPoints : std::vector<Eigen::Vector3d>{}) {
      double x = 0, y = 0;
      if (ndc(p, x, y)) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    for (const auto& p : d.frameMust) {
      double x = 0, y = 0;
      if (!ndc(p, x, y)) {
        behind = true;
        break;
      }
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    if (behind) {
      cam->Dolly(0.7);  // something behind the camera: step back and look again
      continue;
    }
    if (!(x1 > x0) && !(y1 > y0)) break;
    // Centre it: a pan at the focal distance.
    double pos[3], focal[3], up[3], dir[3];
    cam->GetPosition(pos);
    cam->GetFocalPoint(focal);
    cam->GetViewUp(up);
    cam->GetDirectionOfProjection(dir);
    const Eigen::Vector3d u(up[0], up[1], up[2]), f(dir[0], dir[1], dir[2]);
    const Eigen::Vector3d right = f.cross(u).normalized();
    const double halfH = cam->GetDistance() * std::tan(cam->GetViewAngle() * 3.14159265358979323846 / 360);
    // Half the offset at a time, for the same reason as the damped distance below.
    const Eigen::Vector3d shift = 0.5 * (((x0 + x1) / 2) * halfH * aspect * right + ((y0 + y1) / 2) * halfH * u);
    cam->SetPosition(pos[0] + shift.x(), pos[1] + shift.y(), pos[2] + shift.z());
    cam->SetFocalPoint(focal[0] + shift.x(), focal[1] + shift.y(), focal[2] + shift.z());
    const double extent = std::max((x1 - x0) / 2, (y1 - y0) / 2);
    // Damped: the cloud reaches towards the camera, so coming closer grows its near part faster
    // than the rest; small steps, looked at again, settle instead of overshooting.
    const double factor = extent > 0 ? std::clamp(std::pow(0.85 / extent, 0.5), 0.75, 1.35) : 1.0;
    if (std::abs(factor - 1) < 0.03 && std::abs(x0 + x1) < 0.08 && std::abs(y0 + y1) < 0.08) break;
    cam->Dolly(factor);
  }
  d.renderer->ResetCameraClippingRange();
}

}  // namespace gw::ui

#include "worldgen/render.h"

#include "worldgen/random.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gw::worldgen {

namespace {

struct Body {
  int label = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
  const std::vector<Shape>* shapes = nullptr;
  bool table = false;
};

struct SceneHit {
  double t = std::numeric_limits<double>::infinity();
  int label = -1;  // -1: nothing hit
  bool table = false;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d colour = Eigen::Vector3d::Zero();
};

std::vector<Body> bodiesOf(const WorkCell& cell) {
  std::vector<Body> bodies;
  auto add = [&](int label, const std::vector<Shape>& shapes, bool table) {
    Body b;
    b.label = label;
    b.shapes = &shapes;
    b.table = table;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
    for (const auto& s : shapes) {
      lo = lo.cwiseMin(s.boundCentre() - Eigen::Vector3d::Constant(s.boundRadius()));
      hi = hi.cwiseMax(s.boundCentre() + Eigen::Vector3d::Constant(s.boundRadius()));
    }
    b.centre = (lo + hi) / 2;
    b.radius = (hi - lo).norm() / 2;
    bodies.push_back(b);
  };
  add(0, cell.table, true);
  for (const auto& o : cell.objects) add(o.label, o.shapes, false);
  return bodies;
}

bool missesSphere(const Body& b, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d oc = b.centre - origin;
  const double along = oc.dot(dir);
  const double d2 = oc.squaredNorm() - along * along;
  return d2 > b.radius * b.radius || (along < -b.radius);
}

SceneHit trace(const std::vector<Body>& bodies, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  SceneHit best;
  for (const auto& body : bodies) {
    if (!body.table && missesSphere(body, origin, dir)) continue;
    for (const auto& shape : *body.shapes) {
      const auto hit = intersect(shape, origin, dir);
      if (hit && hit->t < best.t) {
        best.t = hit->t;
        best.label = body.label;
        best.table = body.table;
        best.normal = hit->normal;
        best.colour = shape.colour;
      }
    }
  }
  return best;
}

// Wood grain on the table, a faint checker on the objects, so that the image is not flat.
double textureAt(const Eigen::Vector3d& p, bool table) {
  if (table) return 0.86 + 0.14 * std::sin(90 * p.x() + 7 * std::sin(13 * p.y()));
  const long k = static_cast<long>(std::floor(p.x() * 60)) + static_cast<long>(std::floor(p.y() * 60)) +
                 static_cast<long>(std::floor(p.z() * 60));
  return (k & 1) ? 1.0 : 0.9;
}

cv::Vec3b shade(const SceneHit& h, const Eigen::Vector3d& p, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d light = Eigen::Vector3d(0.35, 0.15, 1.0).normalized();
  Eigen::Vector3d n = h.normal;
  if (n.dot(dir) > 0) n = -n;
  const double diffuse = std::max(0.0, n.dot(light));
  const Eigen::Vector3d halfway = (light - dir).normalized();
  const double specular = 0.25 * std::pow(std::max(0.0, n.dot(halfway)), 24);
  const Eigen::Vector3d c = h.colour * textureAt(p, h.table) * (0.30 + 0.70 * diffuse) + Eigen::Vector3d::Constant(specular);
  auto byte = [](double v) { return static_cast<unsigned char>(std::lround(255 * std::clamp(v, 0.0, 1.0))); };
  return {byte(c.z()), byte(c.y()), byte(c.x())};
}

void addKinectNoise(RenderedView& view, const std::vector<Eigen::Vector3d>& normals,
                    const std::vector<Eigen::Vector3d>& rays, std::uint64_t seed) {
  SeededRandom rng(seed ^ 0x4B494E454354ull);
  const int w = view.depth.cols, h = view.depth.rows;
  const double grazingCos = std::cos(75.0 * kPi / 180.0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float z = view.trueDepth.at<float>(v, u);
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const double gauss = rng.normal();
      const double dropDraw = rng.unit();
      if (!(z > 0)) continue;
      bool edge = false;
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const float zn = view.trueDepth.at<float>(vv, uu);
        edge = edge || !(zn > 0) || std::fabs(zn - z) > 0.02f;
      }
      const bool grazing = std::fabs(normals[i].dot(rays[i])) < grazingCos;
      if (grazing || (edge && dropDraw < 0.6) || (!edge && dropDraw < 0.003)) {
        view.depth.at<float>(v, u) = 0;
        continue;
      }
      const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
      const double noisy = z + sigma * gauss;
      const double step = 2.85e-3 * noisy * noisy;
      view.depth.at<float>(v, u) = static_cast<float>(std::max(0.0, std::round(noisy / step) * step));
    }
}

}  // namespace

RenderedView renderView(const WorkCell& cell, const NoiseModel& noise) {
  const Camera& cam = cell.camera;
  const auto bodies = bodiesOf(cell);
  RenderedView view;
  view.bgr = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  view.trueDepth = cv::Mat(cam.height, cam.width, CV_32F, cv::Scalar(0));
  view.labels = cv::Mat(cam.height, cam.width, CV_8U, cv::Scalar(0));
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  view.basePoints.assign(n, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::vector<Eigen::Vector3d> normals(n, Eigen::Vector3d::UnitZ()), rays(n, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d r = cam.cameraToBase.linear();
  const Eigen::Vector3d origin = cam.cameraToBase.translation();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d local = Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0).normalized();
      const Eigen::Vector3d dir = r * local;
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(u);
      rays[i] = dir;
      const SceneHit hit = trace(bodies, origin, dir);
      if (hit.label < 0) {
        const auto grey = static_cast<unsigned char>(40 + 30 * v / cam.height);
        view.bgr.at<cv::Vec3b>(v, u) = {grey, grey, grey};
        continue;
      }
      const Eigen::Vector3d p = origin + hit.t * dir;
      view.basePoints[i] = p;
      normals[i] = hit.normal;
      view.trueDepth.at<float>(v, u) = static_cast<float>(hit.t * local.z());
      view.labels.at<unsigned char>(v, u) = static_cast<unsigned char>(hit.label);
      view.bgr.at<cv::Vec3b>(v, u) = shade(hit, p, dir);
    }
  view.depth = view.trueDepth.clone();
  if (noise.enabled) addKinectNoise(view, normals, rays, noise.seed);
  return view;
}

LidarSpec defaultLidar() {
  LidarSpec spec;
  // Beside the table on the robot's left, looking across it (its x towards -y of the base).
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(0.45, 1.05, 0.35));
  t.rotate(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()));
  spec.sensorToBase = t;
  return spec;
}

LidarScan scanLidar(const WorkCell& cell, const LidarSpec& spec) {
  const auto bodies = bodiesOf(cell);
  LidarScan scan;
  const Eigen::Matrix3d r = spec.sensorToBase.linear();
  const Eigen::Vector3d origin = spec.sensorToBase.translation();
  const Eigen::Isometry3d baseToSensor = spec.sensorToBase.inverse();
  for (int beam = 0; beam < spec.beams; ++beam) {
    const double elevation = (spec.beams > 1 ? spec.minElevationDeg + (spec.maxElevationDeg - spec.minElevationDeg) *
                                                                            beam / (spec.beams - 1)
                                             : spec.minElevationDeg) * kPi / 180;
    for (int column = 0; column < spec.columns; ++column) {
      const double azimuth = 2 * kPi * column / spec.columns;
      const Eigen::Vector3d local(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                  std::sin(elevation));
      const Eigen::Vector3d dir = r * local;
      const SceneHit hit = trace(bodies, origin, dir);
      if (hit.label < 0 || hit.t > spec.maxRange) continue;
      const Eigen::Vector3d p = baseToSensor * (origin + hit.t * dir);
      const double intensity = std::clamp(std::fabs(hit.normal.dot(dir)) * hit.colour.mean() * 1.5, 0.0, 1.0);
      scan.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                               static_cast<float>(intensity));
      scan.labels.push_back(hit.label);
    }
  }
  return scan;
}

}  // namespace gw::worldgen

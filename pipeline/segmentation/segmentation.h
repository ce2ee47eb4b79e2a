// Segmentation: which pixels belong to which object (the paper's masks M_k), and the Segmenter
// interface with its implementations: masks read from a label image or from KITTI labels, and the
// built-in tabletop segmenters (table plane removed, the rest clustered).
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gw::segmentation {

struct ObjectInfo {
  int label = 0;  // the value of this object's pixels in Segmentation::labels
  std::string name;
  bool fragile = false;
};

// A large plane the segmenter found (camera frame, unit normal towards the camera): a support
// (table, floor, shelf: its normal points up) or a wall, cabinet front or other large face, whose
// points are scene, not objects.
struct ScenePlane {
  Eigen::Vector4d planeCamera = Eigen::Vector4d::Zero();
  bool support = false;
  int cells = 0;          // grid cells on it
  double areaM2 = 0;      // the surface those cells see
  int objects = 0;        // objects standing on it (supports only)
};

// An axis-aligned box in the robot base frame (metres).
struct WorkspaceBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// "xmin,ymin,zmin,xmax,ymax,zmax" (metres, C locale); an error names what is wrong.
Result<WorkspaceBox> parseWorkspace(const std::string& text);

struct Segmentation {
  cv::Mat labels;                   // CV_32S, frame size; 0 = background, k = objects[k-1]
  std::vector<ObjectInfo> objects;  // objects[i].label == i + 1
  // The main supporting plane (a x + b y + c z + d = 0, camera frame, unit normal towards the
  // camera), when the segmenter found one: the table, or the floor where no table holds objects.
  std::optional<Eigen::Vector4d> tablePlaneCamera;
  // Every large plane found (the main support among them), largest first: scene context.
  std::vector<ScenePlane> planes;
  // The workspace the objects were looked for in (base frame), when the segmenter used one.
  std::optional<WorkspaceBox> workspace;
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  virtual std::string name() const = 0;
  virtual Result<Segmentation> segment(const Frame& frame) = 0;
};

// Names for labels from a scene file: label -> (name, fragile). Missing labels get "object_k".
struct ObjectNaming {
  std::vector<ObjectInfo> known;
  ObjectInfo infoFor(int label) const;
};

// Reads masks from a file: a PNG label image (8- or 16-bit, one channel; 0 = background,
// k = object k), a COCO-style JSON file or a folder of one PNG per object (mask_formats.h; the
// names come from the file).
class MaskFileSegmenter : public Segmenter {
 public:
  MaskFileSegmenter(std::string path, ObjectNaming naming);
  std::string name() const override { return "mask-file"; }
  Result<Segmentation> segment(const Frame& frame) override;

 private:
  std::string path_;
  ObjectNaming naming_;
};

// Masks from KITTI object labels (label_2.txt): each labelled object's 2D box becomes its mask,
// named by its type ("Car_1", "Pedestrian_1", ...); DontCare boxes are skipped. Boxes overlap in
// KITTI; a pixel belongs to the nearest object (smallest camera-frame z of the label's 3D box).
class KittiLabelSegmenter : public Segmenter {
 public:
  explicit KittiLabelSegmenter(std::string path);
  std::string name() const override { return "kitti-labels"; }
  Result<Segmentation> segment(const Frame& frame) override;

 private:
  std::string path_;
};

struct TabletopParams {
  double planeDistanceM = 0.015;   // RANSAC inlier threshold for the table
  double minHeightM = 0.012;       // object points sit at least this far above the table
  double maxHeightM = 0.5;         // and at most this far
  double maxDepthM = 1.3;          // the tabletop reference pipelines' workspace (Euclidean, peers)
  double clusterToleranceM = 0.03; // Euclidean clustering distance
  int minClusterPoints = 1000;     // smaller clusters are noise, counted at full resolution
  int sampleStride = 2;            // cluster every stride-th pixel, then grow masks back
  int maxObjects = 16;
  // The organized segmenter's edges between neighbouring grid cells (see TabletopSegmenter).
  int creaseSpanCells = 4;          // how far along the grid the crease test looks each way
  double creaseDepthM = 0.005;      // a valley this deep (beyond the chord) is a concave crease
  double colourStepM = 0.008;       // a depth step at least this large ...
  double colourDistance = 60;       // ... with this RGB distance between the cells cuts too
  // Rooms as well as tables (the organized segmenter):
  double maxRangeM = 0;             // farther points are ignored; 0 = the sensor's range
  std::optional<WorkspaceBox> workspace;  // objects only inside it (base frame); see TabletopSegmenter
  double reachM = 1.0;              // the default workspace: this far around the base, this high above the support
  double maxHeightAboveFloorM = 2.0;  // objects on the lowest support (a floor) reach this high
  double minPlaneAreaM2 = 0.3;      // a plane covering less (or under 0.6 m across) is an object's face, not scene
  int maxPlanes = 5;
  double supportTiltDeg = 30;       // a support's normal is this close to up
  // LiDAR scans (no image grid): ground removed, the rest clustered by PCL's k-d tree.
  double lidarClusterToleranceM = 0.5;
  int lidarMinClusterPoints = 25;
  double lidarGroundM = 0.25;       // points this close above the local ground are ground
};

// The built-in segmenter, for tables and rooms. Organized frames, on the image grid of every
// `sampleStride`-th pixel: large planes one after another (RANSAC, then the plane's connected
// regions on the grid of at least `minPlaneAreaM2`): supports (normal within `supportTiltDeg` of
// up: the base frame's z when camera_to_base is known, else the largest plane's normal when it is
// near the camera's up, else the camera's up) and walls; their cells are scene. The cells
// standing above a support, inside its convex hull and within the workspace, then PCL's organized connected
// components (OrganizedConnectedComponentSegmentation) with an edge comparator. Two neighbouring
// cells belong together when they are within `clusterToleranceM`, are not on a concave crease
// (the surface folds away from the camera between them by more than `creaseDepthM` over
// `creaseSpanCells` either side: where a leaning object meets the one it leans on; the convex
// edges of one box do not cut), and are not on a colour edge that is also a depth step. Masks
// are grown back to full resolution; objects are numbered left to right by their image centroid.
// A component must stand on its support (its lowest cells near the plane), or touch (or lie
// within 10 cm of) one that does, which it then joins. Planes after the first must be 0.6 m
// across and `minPlaneAreaM2` large to be scene. The workspace: the
// `workspace` box when given; else, with camera_to_base known (not the identity), `reachM` around
// the base and from the main support up to `reachM` above it; else everything within
// `maxRangeM`, up to `maxHeightM` above a table (a support with another below it) and
// `maxHeightAboveFloorM` above the lowest support. Thresholds grow with depth as a Kinect's noise
// does (unchanged within 1.3 m). LiDAR scans go to LidarClusterSegmenter.
class TabletopSegmenter : public Segmenter {
 public:
  explicit TabletopSegmenter(TabletopParams params = {}, ObjectNaming naming = {});
  std::string name() const override { return "tabletop"; }
  Result<Segmentation> segment(const Frame& frame) override;

 private:
  TabletopParams params_;
  ObjectNaming naming_;
};

// LiDAR scans without masks: the ground removed (a RANSAC plane near up, its height per 4 m cell
// taken from the low end of the heights there), the rest clustered by PCL's Euclidean cluster
// extraction (k-d tree, `lidarClusterToleranceM`, the tolerance growing beyond 15 m as the scan
// thins out; a cluster longer than 8 m is clustered again at finer tolerances); clusters of an
// object's size (at most 8 m long, 3.5 m high), the 2 * `maxObjects` nearest, numbered left to
// right. Each cluster's projection into the image (the convex hull of its points' pixels, nearer
// clusters painted over farther ones; a pixel whose drawn point is another's goes to that one) is
// its mask.
class LidarClusterSegmenter : public Segmenter {
 public:
  explicit LidarClusterSegmenter(TabletopParams params = {}, ObjectNaming naming = {});
  std::string name() const override { return "lidar-clusters"; }
  Result<Segmentation> segment(const Frame& frame) override;

 private:
  TabletopParams params_;
  ObjectNaming naming_;
};

// The classic unorganized pipeline (PCL): RANSAC table plane, the points in the prism over the
// table's convex hull, Euclidean clusters from a k-d tree. The reference `bench perceive` times
// and compares the organized segmenter against.
class EuclideanTabletopSegmenter : public Segmenter {
 public:
  explicit EuclideanTabletopSegmenter(TabletopParams params = {}, ObjectNaming naming = {});
  std::string name() const override { return "tabletop-euclidean"; }
  Result<Segmentation> segment(const Frame& frame) override;

 private:
  TabletopParams params_;
  ObjectNaming naming_;
};

// One pass over the labels: per object (index k-1 for label k) its pixel count, mean pixel
// (NaN when empty) and bounding box.
struct MaskStatistics {
  std::vector<int> pixels;
  std::vector<cv::Point2d> centroids;
  std::vector<cv::Rect> boxes;
};
MaskStatistics maskStatistics(const Segmentation& segmentation);

// Mean pixel of each label's mask; index k-1 for label k; NaN for an empty label.
std::vector<cv::Point2d> maskCentroids(const Segmentation& segmentation);
std::vector<int> maskPixelCounts(const Segmentation& segmentation);

}  // namespace gw::segmentation

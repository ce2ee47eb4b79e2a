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

struct Segmentation {
  cv::Mat labels;                   // CV_32S, frame size; 0 = background, k = objects[k-1]
  std::vector<ObjectInfo> objects;  // objects[i].label == i + 1
  // The supporting plane (a x + b y + c z + d = 0, camera frame, unit normal towards the camera),
  // when the segmenter found one.
  std::optional<Eigen::Vector4d> tablePlaneCamera;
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
  double maxDepthM = 1.3;          // the workspace: farther points are background, not objects
  double clusterToleranceM = 0.03; // Euclidean clustering distance
  int minClusterPoints = 1000;     // smaller clusters are noise, counted at full resolution
  int sampleStride = 2;            // cluster every stride-th pixel, then grow masks back
  int maxObjects = 16;
  // The organized segmenter's edges between neighbouring grid cells (see TabletopSegmenter).
  int creaseSpanCells = 4;          // how far along the grid the crease test looks each way
  double creaseDepthM = 0.005;      // a valley this deep (beyond the chord) is a concave crease
  double colourStepM = 0.008;       // a depth step at least this large ...
  double colourDistance = 60;       // ... with this RGB distance between the cells cuts too
};

// The organized tabletop segmenter, on the image grid of every `sampleStride`-th pixel: RANSAC
// table plane, the cells above it inside the table's convex hull, then PCL's organized connected
// components (OrganizedConnectedComponentSegmentation) with an edge comparator. Two neighbouring
// cells belong together when they are within `clusterToleranceM`, are not on a concave crease
// (the surface folds away from the camera between them by more than `creaseDepthM` over
// `creaseSpanCells` either side: where a leaning object meets the one it leans on; the convex
// edges of one box do not cut), and are not on a colour edge that is also a depth step. Masks
// are grown back to full resolution; objects are numbered left to right by their image centroid.
class TabletopSegmenter : public Segmenter {
 public:
  explicit TabletopSegmenter(TabletopParams params = {}, ObjectNaming naming = {});
  std::string name() const override { return "tabletop"; }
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

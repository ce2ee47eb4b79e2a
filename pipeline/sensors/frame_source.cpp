#include "sensors/frame_source.h"
#include "core/numbers.h"

#include "sensors/pcd_input.h"
#include "sensors/rgbd_input.h"

#include <utility>

namespace gw::sensors {
namespace {

Status checkIndex(int index, int count, const std::string& what) {
  if (index < 0 || index >= count)
    return makeError(what + ": frame " + std::to_string(index) + " does not exist (" +
                     std::to_string(count) + " frame" + (count == 1 ? "" : "s") + ")");
  return {};
}

}  // namespace

PcdSource::PcdSource(std::string path, Eigen::Isometry3d cameraToBase)
    : path_(std::move(path)), cameraToBase_(cameraToBase) {}

std::string PcdSource::describe() const { return "organized PCD " + path_; }

Result<Frame> PcdSource::frame(int index) {
  if (auto st = checkIndex(index, 1, path_); !st) return Error{st.error()};
  auto f = loadOrganizedPcd(path_);
  if (f) f->cameraToBase = cameraToBase_;
  return f;
}

RgbdSource::RgbdSource(std::vector<RgbdPaths> frames, double depthScale, Intrinsics K,
                       std::vector<Eigen::Isometry3d> cameraToBase, double rateHz)
    : frames_(std::move(frames)),
      depthScale_(depthScale),
      K_(K),
      cameraToBase_(std::move(cameraToBase)),
      rateHz_(rateHz) {}

std::string RgbdSource::describe() const {
  if (frames_.empty()) return "RGB-D sequence with no frames";
  if (frames_.size() == 1)
    return "RGB-D pair " + frames_[0].rgb + " + " + frames_[0].depth + " (depth scale " +
           formatGeneral(depthScale_) + ")";
  return "RGB-D sequence of " + std::to_string(frames_.size()) + " frames from " +
         frames_.front().rgb + " (depth scale " + formatGeneral(depthScale_) + ")";
}

Result<Frame> RgbdSource::frame(int index) {
  const std::string what = frames_.empty() ? "RGB-D source" : frames_.front().rgb;
  if (auto st = checkIndex(index, frameCount(), what); !st) return Error{st.error()};
  const auto& paths = frames_[size_t(index)];
  auto f = loadRgbd(paths.rgb, paths.depth, depthScale_, K_);
  if (!f) return f;
  if (!cameraToBase_.empty())
    f->cameraToBase = cameraToBase_.size() == frames_.size() ? cameraToBase_[size_t(index)]
                                                             : cameraToBase_.front();
  f->timestampS = rateHz_ > 0 ? index / rateHz_ : 0.0;
  return f;
}

LidarCameraSource::LidarCameraSource(std::string imagePath, std::string lidarPath,
                                     LidarCalibration calib, Eigen::Isometry3d cameraToBase)
    : imagePath_(std::move(imagePath)),
      lidarPath_(std::move(lidarPath)),
      calib_(std::move(calib)),
      cameraToBase_(cameraToBase) {}

std::string LidarCameraSource::describe() const {
  return "camera image " + imagePath_ + " with LiDAR scan " + lidarPath_ + " (calibration " +
         calib_.source + ")";
}

Result<Frame> LidarCameraSource::frame(int index) {
  if (auto st = checkIndex(index, 1, imagePath_); !st) return Error{st.error()};
  auto f = loadLidarCamera(imagePath_, lidarPath_, calib_);
  if (f) f->cameraToBase = cameraToBase_;
  return f;
}

}  // namespace gw::sensors

#include "calibration/board_pose.h"

#include "core/numbers.h"

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace gw::calibration {
namespace {

cv::Mat cameraMatrix(const Intrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}

cv::Mat distortionOf(const Intrinsics& K) {
  if (!K.distorted()) return cv::Mat::zeros(1, 5, CV_64F);
  cv::Mat d(1, static_cast<int>(K.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < K.distortion.size(); ++i) d.at<double>(0, static_cast<int>(i)) = K.distortion[i];
  return d;
}

Eigen::Isometry3d poseFrom(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Re;
  T.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  return T;
}

// interpolateCornersCharuco refines each corner with a window bounded by its distance to the
// nearest marker corner, which for small squares leaves it where the markers' homography put it:
// half a pixel off (OpenCV 4.6 puts marker corners at pixel edges, cornerSubPix at pixel
// centres). The corners are refined again here with a window sized from the board as seen.
void refineCorners(const cv::Mat& grey, std::vector<cv::Point2f>& corners, const std::vector<int>& ids,
                   const BoardSpec& spec) {
  if (corners.size() < 2) return;
  const int perRow = spec.columns - 1;
  // The image size of a square: the shortest distance between two found neighbours.
  double squarePx = 1e9;
  for (std::size_t i = 0; i < ids.size(); ++i)
    for (std::size_t j = 0; j < ids.size(); ++j) {
      const int a = ids[i], b = ids[j];
      const bool neighbours = (b == a + 1 && a / perRow == b / perRow) || b == a + perRow;
      if (neighbours) squarePx = std::min(squarePx, static_cast<double>(cv::norm(corners[i] - corners[j])));
    }
  if (squarePx > 1e8) return;
  const double gapPx = squarePx * (spec.squareM - spec.markerM) / (2 * spec.squareM);
  // The window reaches 0.8 of the way to the markers' corners (which would pull the estimate).
  const int half = std::clamp(static_cast<int>(std::lround(0.8 * gapPx)), 2, 10);
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
}

}  // namespace

Result<BoardObservation> observeBoard(const cv::Mat& image, const Intrinsics& K, const BoardSpec& spec,
                                      const std::string& imageName) {
  if (image.empty()) return makeError(imageName + ": the image is empty");
  if (!(K.fx > 0 && K.fy > 0)) return makeError(imageName + ": the intrinsics need fx and fy above 0");
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  else grey = image;
  if (grey.depth() != CV_8U) return makeError(imageName + ": expected an 8-bit image");
  const cv::Ptr<cv::aruco::CharucoBoard> board = makeBoard(spec);
  const std::string what = "the board " + boardSpecText(spec);
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;  // the chessboard corners are refined instead
  std::vector<std::vector<cv::Point2f>> markerCorners, rejected;
  std::vector<int> markerIds;
  const cv::Mat A = cameraMatrix(K), D = distortionOf(K);
  BoardObservation obs;
  try {
    cv::aruco::detectMarkers(grey, board->dictionary, markerCorners, markerIds, params, rejected);
    obs.markers = static_cast<int>(markerIds.size());
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    if (!markerIds.empty())
      cv::aruco::interpolateCornersCharuco(markerCorners, markerIds, grey, board, corners, ids, A, D, 2);
    refineCorners(grey, corners, ids, spec);
    const int found = static_cast<int>(ids.size());
    if (found < kMinCorners)
      return makeError(imageName + ": too few ChArUco corners: " + std::to_string(found) + " of " +
                       std::to_string(spec.cornerCount()) + " found (" + std::to_string(obs.markers) +
                       " markers decoded), at least " + std::to_string(kMinCorners) +
                       " are needed; is " + what + " in view, lit evenly and the one printed (size, dictionary)?");
    if (cv::aruco::testCharucoCornersCollinear(board, ids))
      return makeError(imageName + ": the " + std::to_string(found) +
                       " ChArUco corners found lie on one line: the pose cannot be estimated; show more of the board");
    cv::Vec3d rvec, tvec;
    if (!cv::aruco::estimatePoseCharucoBoard(corners, ids, board, A, D, rvec, tvec, false))
      return makeError(imageName + ": the pose of " + what + " could not be estimated from " +
                       std::to_string(found) + " corners");
    std::vector<cv::Point3f> object;
    for (int id : ids) object.push_back(board->chessboardCorners[static_cast<std::size_t>(id)]);
    cv::Mat r(rvec), t(tvec);
    cv::solvePnPRefineLM(object, corners, A, D, r, t);
    // A corner that an edge in front of the board (an object standing on it, its shadow) pulled
    // off lies far from where the others put it: such corners are dropped once and the pose
    // refined on the rest.
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object, r, t, A, D, projected);
    std::vector<double> residuals;
    for (std::size_t i = 0; i < corners.size(); ++i) residuals.push_back(cv::norm(corners[i] - projected[i]));
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double limit = std::max(0.25, 3.0 * sorted[sorted.size() / 2]);
    std::vector<cv::Point3f> keptObject;
    std::vector<cv::Point2f> keptCorners;
    std::vector<int> keptIds;
    for (std::size_t i = 0; i < corners.size(); ++i)
      if (residuals[i] <= limit) {
        keptObject.push_back(object[i]);
        keptCorners.push_back(corners[i]);
        keptIds.push_back(ids[i]);
      }
    if (static_cast<int>(keptIds.size()) >= kMinCorners && keptIds.size() < ids.size() &&
        !cv::aruco::testCharucoCornersCollinear(board, keptIds)) {
      object = std::move(keptObject);
      corners = std::move(keptCorners);
      ids = std::move(keptIds);
      cv::solvePnPRefineLM(object, corners, A, D, r, t);
    }
    rvec = cv::Vec3d(r);
    tvec = cv::Vec3d(t);
    cv::projectPoints(object, rvec, tvec, A, D, projected);
    double sum = 0;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const cv::Point2f e = corners[i] - projected[i];
      sum += e.dot(e);
      obs.corners.push_back({ids[i], corners[i], projected[i]});
    }
    obs.reprojectionErrorPx = std::sqrt(sum / static_cast<double>(corners.size()));
    obs.boardToCamera = poseFrom(rvec, tvec);
  } catch (const cv::Exception& e) {
    return makeError(imageName + ": OpenCV could not read " + what + " (" + e.what() + ")");
  }
  if (obs.boardToCamera.translation().z() <= 0)
    return makeError(imageName + ": the board's pose puts it behind the camera; the intrinsics may be wrong");
  return obs;
}

BoardCalibration calibrateFromObservation(const BoardObservation& observation, const Eigen::Isometry3d& boardToBase) {
  BoardCalibration c;
  c.observation = observation;
  c.boardToBase = boardToBase;
  c.cameraToBase = boardToBase * observation.boardToCamera.inverse();
  return c;
}

cv::Mat drawObservation(const cv::Mat& image, const BoardObservation& observation) {
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4) cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  else out = image.clone();
  const int scale = std::max(1, out.cols / 640);
  for (const auto& c : observation.corners) {
    cv::circle(out, c.reprojected, 5 * scale, cv::Scalar(0, 0, 255), scale, cv::LINE_AA);
    cv::drawMarker(out, c.pixel, cv::Scalar(0, 200, 0), cv::MARKER_CROSS, 10 * scale, scale, cv::LINE_AA);
    cv::putText(out, std::to_string(c.id), c.pixel + cv::Point2f(4.0f * scale, -4.0f * scale),
                cv::FONT_HERSHEY_SIMPLEX, 0.35 * scale, cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
  }
  const std::string label = std::to_string(observation.corners.size()) + " corners, reprojection error " +
                            formatFixed(observation.reprojectionErrorPx, 3) + " px";
  cv::putText(out, label, cv::Point(8, 20 * scale), cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale, cv::Scalar(0, 0, 0),
              3 * scale, cv::LINE_AA);
  cv::putText(out, label, cv::Point(8, 20 * scale), cv::FONT_HERSHEY_SIMPLEX, 0.55 * scale, cv::Scalar(255, 255, 255),
              scale, cv::LINE_AA);
  return out;
}

}  // namespace gw::calibration

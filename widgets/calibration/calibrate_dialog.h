// The Calibrate dialog: the camera-to-base transform of the scene from an image of a ChArUco
// board lying at a known pose (pipeline/calibration), with the corners found drawn on the image
// and the reprojection error, or a table-frame guess from the frame shown; Apply hands it to the
// scene (SceneFacet::applyCameraToBase: the frame is perceived again, one undo step).
#pragma once

#include "calibration/board_pose.h"
#include "core/result.h"

#include <Eigen/Geometry>

#include <QDialog>

#include <optional>

class QLabel;
class QLineEdit;
class QPushButton;

namespace gw::ui {

class SceneFacet;

class CalibrateDialog : public QDialog {
  Q_OBJECT

 public:
  explicit CalibrateDialog(SceneFacet& scene, QWidget* parent = nullptr);

  QLineEdit& imageEdit() { return *image_; }
  QLineEdit& intrinsicsEdit() { return *intrinsics_; }
  QLineEdit& boardEdit() { return *board_; }
  QLineEdit& boardPoseEdit() { return *boardPose_; }
  QPushButton& applyButton() { return *apply_; }
  QString resultText() const;
  const QImage& preview() const { return preview_; }

  // Finds the board in the image and computes camera_to_base; the result (or why not) is shown.
  Status detect();
  // The table-frame guess from the frame the scene shows.
  Status guessTableFrame();
  // Hands the last result to the scene.
  Status apply();

 private:
  SceneFacet& scene_;
  QLineEdit *image_, *intrinsics_, *board_, *boardPose_;
  QLabel *picture_, *result_;
  QPushButton *apply_;
  QImage preview_;
  std::optional<Eigen::Isometry3d> cameraToBase_;
  QString label_;

  void showPicture(const QImage& image);
  void browse(QLineEdit* edit, const QString& title, const QString& filter);
  Status refuse(const QString& why);
};

}  // namespace gw::ui

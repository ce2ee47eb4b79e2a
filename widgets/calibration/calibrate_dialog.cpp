#include "calibration/calibrate_dialog.h"

#include "calibration/calibration_json.h"
#include "calibration/table_frame.h"
#include "core/numbers.h"
#include "sensors/image_decode.h"
#include "sensors/intrinsics_io.h"
#include "session/scene_facet.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace gw::ui {
namespace {

QString calibrationText(const std::string& s) { return QString::fromStdString(s); }

QString calibrationPoint(const Eigen::Vector3d& p) {
  return QStringLiteral("[%1, %2, %3]")
      .arg(calibrationText(formatFixed(p.x(), 3)), calibrationText(formatFixed(p.y(), 3)), calibrationText(formatFixed(p.z(), 3)));
}

QImage calibrationPreview(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return QImage(rgb.data, rgb.cols, rgb.rows, static_cast<int>(rgb.step), QImage::Format_RGB888).copy();
}

}  // namespace

CalibrateDialog::CalibrateDialog(SceneFacet& scene, QWidget* parent) : QDialog(parent), scene_(scene) {
  setWindowTitle(tr("Calibrate the camera to the robot base"));
  image_ = new QLineEdit(this);
  intrinsics_ = new QLineEdit(this);
  board_ = new QLineEdit(QStringLiteral("charuco:7x5:0.04:0.03:DICT_5X5_100"), this);
  boardPose_ = new QLineEdit(this);
  image_->setPlaceholderText(tr("an image of the board (PNG, JPEG)"));
  intrinsics_->setPlaceholderText(tr("fx,fy,cx,cy, an Open3D JSON or a camera_info YAML"));
  boardPose_->setPlaceholderText(tr("{\"board_to_base\": 4x4}"));
  if (const auto current = scene.current()) {
    const Intrinsics& K = current->frame().K;
    intrinsics_->setText(QStringLiteral("%1,%2,%3,%4")
                             .arg(calibrationText(formatShortest(K.fx)), calibrationText(formatShortest(K.fy)),
                                  calibrationText(formatShortest(K.cx)), calibrationText(formatShortest(K.cy))));
  }
  auto row = [this](QLineEdit* edit, const QString& title, const QString& filter) {
    auto* box = new QHBoxLayout;
    box->addWidget(edit, 1);
    auto* pick = new QPushButton(tr("Browse..."), this);
    connect(pick, &QPushButton::clicked, this, [this, edit, title, filter] { browse(edit, title, filter); });
    box->addWidget(pick);
    return box;
  };
  auto* form = new QFormLayout;
  form->addRow(tr("Image"), row(image_, tr("Image of the board"), tr("Images (*.png *.jpg *.jpeg)")));
  form->addRow(tr("Intrinsics"), intrinsics_);
  form->addRow(tr("Board"), board_);
  form->addRow(tr("Board pose"), row(boardPose_, tr("The board's pose in the base frame"), tr("JSON (*.json)")));
  picture_ = new QLabel(this);
  picture_->setMinimumSize(640, 480);
  picture_->setAlignment(Qt::AlignCenter);
  picture_->setText(tr("Detect the board to see the corners found"));
  result_ = new QLabel(this);
  result_->setWordWrap(true);
  result_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  auto* detect = new QPushButton(tr("Detect board"), this);
  auto* guess = new QPushButton(tr("Table frame (guess)"), this);
  guess->setToolTip(calibrationText(calibration::kTableFrameNote));
  apply_ = new QPushButton(tr("Apply to the scene"), this);
  apply_->setEnabled(false);
  connect(detect, &QPushButton::clicked, this, [this] { (void)this->detect(); });
  connect(guess, &QPushButton::clicked, this, [this] { (void)guessTableFrame(); });
  connect(apply_, &QPushButton::clicked, this, [this] {
    if (this->apply()) accept();
  });
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
  buttons->addButton(detect, QDialogButtonBox::ActionRole);
  buttons->addButton(guess, QDialogButtonBox::ActionRole);
  buttons->addButton(apply_, QDialogButtonBox::AcceptRole);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form);
  layout->addWidget(picture_, 1);
  layout->addWidget(result_);
  layout->addWidget(buttons);
}

QString CalibrateDialog::resultText() const { return result_->text(); }

void CalibrateDialog::browse(QLineEdit* edit, const QString& title, const QString& filter) {
  const QString path = QFileDialog::getOpenFileName(this, title, edit->text(), filter);
  if (!path.isEmpty()) edit->setText(path);
}

void CalibrateDialog::showPicture(const QImage& image) {
  preview_ = image;
  picture_->setPixmap(QPixmap::fromImage(image).scaled(picture_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
}

Status CalibrateDialog::refuse(const QString& why) {
  cameraToBase_.reset();
  apply_->setEnabled(false);
  result_->setText(tr("Not calibrated: %1").arg(why));
  return makeError(why.toStdString());
}

Status CalibrateDialog::detect() {
  const std::string imagePath = image_->text().trimmed().toStdString();
  if (imagePath.empty()) return refuse(tr("choose an image of the board"));
  auto spec = calibration::parseBoardSpec(board_->text().trimmed().toStdString());
  if (!spec) return refuse(calibrationText(spec.error()));
  const std::string kText = intrinsics_->text().trimmed().toStdString();
  auto K = kText.find(',') != std::string::npos ? sensors::parseIntrinsics(kText) : sensors::loadIntrinsicsFile(kText);
  if (!K) return refuse(calibrationText(K.error()));
  if (boardPose_->text().trimmed().isEmpty()) return refuse(tr("choose the board's pose file ({\"board_to_base\": 4x4})"));
  auto boardToBase = calibration::loadBoardToBase(boardPose_->text().trimmed().toStdString());
  if (!boardToBase) return refuse(calibrationText(boardToBase.error()));
  auto image = sensors::decodeImageFile(imagePath, cv::IMREAD_COLOR);
  if (!image) return refuse(calibrationText(image.error()));
  if (auto st = sensors::fitIntrinsicsToImage(*K, image->cols, image->rows, imagePath); !st) return refuse(calibrationText(st.error()));
  auto obs = calibration::observeBoard(*image, *K, *spec, imagePath);
  if (!obs) {
    showPicture(calibrationPreview(*image));
    return refuse(calibrationText(obs.error()));
  }
  const auto c = calibration::calibrateFromObservation(*obs, *boardToBase);
  showPicture(calibrationPreview(calibration::drawObservation(*image, *obs)));
  cameraToBase_ = c.cameraToBase;
  label_ = tr("calibrated from %1").arg(QFileInfo(image_->text().trimmed()).fileName());
  result_->setText(tr("%1 of %2 corners (%3 markers), reprojection error %4 px; the camera at %5 m in the base frame, "
                      "the board %6 m from it")
                       .arg(obs->corners.size())
                       .arg(spec->cornerCount())
                       .arg(obs->markers)
                       .arg(calibrationText(formatFixed(obs->reprojectionErrorPx, 3)))
                       .arg(calibrationPoint(c.cameraToBase.translation()))
                       .arg(calibrationText(formatFixed(obs->boardToCamera.translation().norm(), 3))));
  apply_->setEnabled(true);
  return {};
}

Status CalibrateDialog::guessTableFrame() {
  const auto current = scene_.current();
  if (!current) return refuse(tr("open and perceive a frame first: the guess is made from its support plane"));
  auto t = calibration::tableFrameFromFrame(current->frame());
  if (!t) return refuse(calibrationText(t.error()));
  cameraToBase_ = t->cameraToBase;
  label_ = tr("table frame: a GUESS, not a calibration");
  result_->setText(tr("Table frame (a GUESS): the camera %1 m above the support plane. %2")
                       .arg(calibrationText(formatFixed(t->cameraHeightM, 3)), calibrationText(calibration::kTableFrameNote)));
  apply_->setEnabled(true);
  return {};
}

Status CalibrateDialog::apply() {
  if (!cameraToBase_) return refuse(tr("detect the board (or make the table-frame guess) first"));
  return scene_.applyCameraToBase(*cameraToBase_, label_);
}

}  // namespace gw::ui

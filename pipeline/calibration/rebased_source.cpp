#include "calibration/rebased_source.h"

namespace gw::calibration {

RebasedSource::RebasedSource(std::shared_ptr<sensors::FrameSource> inner, const Eigen::Isometry3d& correction,
                             std::string label)
    : inner_(std::move(inner)), correction_(correction), label_(std::move(label)) {}

std::string RebasedSource::describe() const { return inner_->describe() + " (" + label_ + ")"; }

Result<Frame> RebasedSource::frame(int index) {
  auto f = inner_->frame(index);
  if (f) f->cameraToBase = correction_ * f->cameraToBase;
  return f;
}

std::shared_ptr<sensors::FrameSource> rebaseSource(const std::shared_ptr<sensors::FrameSource>& source,
                                                   const Eigen::Isometry3d& current,
                                                   const Eigen::Isometry3d& calibrated, const std::string& label) {
  std::shared_ptr<sensors::FrameSource> inner = source;
  Eigen::Isometry3d innerCurrent = current;  // the frame's camera_to_base in the inner source
  if (auto* rebased = dynamic_cast<RebasedSource*>(source.get())) {
    inner = rebased->inner();
    innerCurrent = rebased->correction().inverse() * current;
  }
  return std::make_shared<RebasedSource>(inner, calibrated * innerCurrent.inverse(), label);
}

}  // namespace gw::calibration

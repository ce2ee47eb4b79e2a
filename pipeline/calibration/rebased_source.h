// A frame source whose frames are moved into a new robot base frame: every frame's
// camera_to_base is premultiplied by one correction (new_base <- old_base), so a sequence keeps
// its camera motion. How a calibration applied in the workbench reaches the frames it perceives
// (and how its undo takes it back: the inner source is kept as it was).
#pragma once

#include "sensors/frame_source.h"

#include <Eigen/Geometry>

#include <memory>
#include <string>

namespace gw::calibration {

class RebasedSource : public sensors::FrameSource {
 public:
  RebasedSource(std::shared_ptr<sensors::FrameSource> inner, const Eigen::Isometry3d& correction, std::string label);
  std::string describe() const override;
  int frameCount() const override { return inner_->frameCount(); }
  double frameRateHz() const override { return inner_->frameRateHz(); }
  double frameTimeS(int index) const override { return inner_->frameTimeS(index); }
  Result<Frame> frame(int index) override;

  const std::shared_ptr<sensors::FrameSource>& inner() const { return inner_; }
  const Eigen::Isometry3d& correction() const { return correction_; }
  const std::string& label() const { return label_; }

 private:
  std::shared_ptr<sensors::FrameSource> inner_;
  Eigen::Isometry3d correction_;
  std::string label_;
};

// The source whose frame `index` (now at `current` camera_to_base) sits at `calibrated`: the
// inner source of `source` when it is already rebased, wrapped with the one correction.
std::shared_ptr<sensors::FrameSource> rebaseSource(const std::shared_ptr<sensors::FrameSource>& source,
                                                   const Eigen::Isometry3d& current,
                                                   const Eigen::Isometry3d& calibrated, const std::string& label);

}  // namespace gw::calibration

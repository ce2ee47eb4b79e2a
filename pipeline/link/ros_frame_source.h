// Live frames from ROS camera topics through rosbridge: colour + depth images paired by stamp
// with their camera info, or PointCloud2 clouds. Offers only the newest frame: a busy consumer
// makes newer frames replace the one pending, never a growing queue.
#pragma once

#include <Eigen/Geometry>
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "core/frame.h"
#include "core/result.h"
#include "link/ros_messages.h"
#include "link/rosbridge_client.h"
#include "sensors/frame_source.h"

namespace gw::link {

struct RosLiveSourceSettings {
  // Empty names are not subscribed. Colour and depth go together; a cloud topic alone works too.
  std::string colourTopic = "/camera/color/image_raw";
  std::string depthTopic = "/camera/aligned_depth_to_color/image_raw";
  std::string cameraInfoTopic = "/camera/color/camera_info";
  std::string cloudTopic;
  Intrinsics intrinsics;  // used while no camera info has arrived (and when its topic is empty)
  double pairToleranceS = 0.020;             // colour and depth stamps this close make one frame
  double depthScale16U = kRosDepthScale16U;  // raw 16UC1 units per metre
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  int throttleRateMs = 0;  // asks rosbridge to send at most one message per this interval
  int pairingWindow = 8;   // decoded images kept per topic while they wait for a partner
};

// Lives in one thread (the client's); frame() is called from that thread too.
class RosLiveSource : public QObject, public FrameSource {
  Q_OBJECT

 public:
  // `client` must outlive the source.
  explicit RosLiveSource(RosbridgeClient& client, RosLiveSourceSettings settings = {},
                         QObject* parent = nullptr);
  ~RosLiveSource() override;

  std::string describe() const override;
  int frameCount() const override { return latest_ ? 1 : 0; }  // 1: the newest frame
  double frameRateHz() const override { return rateHz_; }      // measured from arrivals
  Result<Frame> frame(int index) override;

  // While busy, arriving frames replace the one pending frame (each one replaced is dropped);
  // setBusy(false) makes the pending frame the newest and emits frameReady().
  void setBusy(bool busy);
  bool isBusy() const { return busy_; }
  bool hasPending() const { return pending_.has_value(); }
  std::uint64_t framesReceived() const { return received_; }
  std::uint64_t framesDropped() const { return dropped_; }
  std::uint64_t imagesUnpaired() const { return unpaired_; }
  std::uint64_t errorCount() const { return errors_; }
  QString lastError() const { return lastError_; }
  std::optional<Intrinsics> cameraInfo() const { return cameraInfo_; }
  const RosLiveSourceSettings& settings() const { return settings_; }

 signals:
  void frameReady();
  void error(const QString& message);  // a message that could not be used; names the topic
  void statusLine(const QString& line);

 private:
  void onMessage(const std::string& topic, const nlohmann::json& msg);
  void onImage(bool isColour, const nlohmann::json& msg);
  void onCameraInfo(const nlohmann::json& msg);
  void onCloud(const nlohmann::json& msg);
  void pair(const RosImage& colour, const RosImage& depth);
  void offer(Frame frame);
  void fail(const std::string& message);
  std::optional<Intrinsics> intrinsics() const;

  RosbridgeClient& client_;
  RosLiveSourceSettings settings_;
  std::deque<RosImage> colours_, depths_;
  std::optional<Intrinsics> cameraInfo_;
  std::optional<Frame> latest_, pending_;
  bool busy_ = false;
  bool warnedNoInfo_ = false;
  std::uint64_t received_ = 0, dropped_ = 0, unpaired_ = 0, errors_ = 0;
  QString lastError_;
  QElapsedTimer sinceLastFrame_;
  double rateHz_ = 0;
};

}  // namespace gw::link

// What every live frame source shares, whatever carries its messages (rosbridge, the Foxglove
// WebSocket protocol): colour and depth images paired by stamp with the newest camera info, or
// clouds one frame each; and the hold-and-drop policy: only the newest frame is offered, and a
// busy consumer makes newer frames replace the one pending, never a growing queue.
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
#include "transport/ros_messages.h"
#include "sensors/frame_source.h"

namespace gw::transport {

// The topics a live source makes frames from, and how.
struct LiveTopics {
  // Empty names are not subscribed. Colour and depth go together; a cloud topic alone works too.
  std::string colourTopic = "/camera/color/image_raw";
  std::string depthTopic = "/camera/aligned_depth_to_color/image_raw";
  std::string cameraInfoTopic = "/camera/color/camera_info";
  std::string cloudTopic;
  Intrinsics intrinsics;  // used while no camera info has arrived (and when its topic is empty)
  double pairToleranceS = 0.020;             // colour and depth stamps this close make one frame
  double depthScale16U = kRosDepthScale16U;  // raw 16UC1 units per metre
  Eigen::Isometry3d cameraToBase = Eigen::Isometry3d::Identity();
  int pairingWindow = 8;  // decoded images kept per topic while they wait for a partner
};

// Lives in one thread (its connection's); frame() is called from that thread too.
class LiveFrameSource : public QObject, public sensors::FrameSource {
  Q_OBJECT

 public:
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
  const LiveTopics& topics() const { return topics_; }

 signals:
  void frameReady();
  // A frame arrived while busy: it waits as the pending one (a watch of the cell may look at it).
  void frameHeld(const gw::Frame& frame);
  void error(const QString& message);  // a message that could not be used; names the topic
  void statusLine(const QString& line);
  void linkLost(const QString& why);  // the connection dropped (the source reconnects)

 protected:
  explicit LiveFrameSource(LiveTopics topics, QObject* parent = nullptr);

  // A decoded image of the colour or the depth topic: paired with the nearest partner.
  void takeImage(bool isColour, RosImage image);
  void takeCameraInfo(const RosCameraInfo& info) { cameraInfo_ = info.K; }
  void takeCloud(const pcl::PCLPointCloud2& cloud, double stampS);
  void fail(const std::string& message);
  // The topics in one phrase, for describe(): "/c + /d (camera info /i)".
  std::string topicsText() const;

 private:
  void pair(const RosImage& colour, const RosImage& depth);
  void offer(Frame frame);
  std::optional<Intrinsics> intrinsics() const;

  LiveTopics topics_;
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

}  // namespace gw::transport

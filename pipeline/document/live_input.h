// The workbench's live input: one stream from a rosbridge v2 or a Foxglove WebSocket server,
// its connection and its frame source, and the hold policy: the newest frame is taken only when
// nothing holds the stream (perception busy, the loop running, a step approved, a plan
// executing: the document answers through `holds`), else it waits and newer ones replace it.
// Qt Core only; the Workbench owns one and perceives each frame it hands over.
#pragma once

#include "core/frame.h"
#include "document/health.h"
#include "rosbridge/ros_frame_source.h"
#include "transport/live_source.h"

#include <QObject>
#include <QString>

#include <functional>
#include <memory>
#include <string>

namespace gw::rosbridge {
class RosbridgeClient;
}
namespace gw::foxglove {
class FoxgloveClient;
}

namespace gw::document {

// What carries a live stream.
enum class LiveProtocol { Rosbridge, Foxglove };

class LiveInput : public QObject {
  Q_OBJECT

 public:
  // `holds` is asked whenever a frame arrives or resume() is called.
  explicit LiveInput(std::function<bool()> holds, QObject* parent = nullptr);
  ~LiveInput() override;

  // Connects to ws:// or wss:// URL and subscribes to `topics`; an error (nothing opened) for
  // any other URL. Replaces an open stream.
  Status open(const QString& url, const rosbridge::RosLiveSourceSettings& topics, LiveProtocol protocol);
  void close();
  bool isOpen() const { return source_ != nullptr; }
  QString url() const { return url_; }
  const transport::LiveFrameSource* source() const { return source_.get(); }
  int framesTaken() const { return taken_; }

  // Lets the pending frame through once nothing holds the stream any more.
  void resume();

 signals:
  // A frame taken from the stream, and its one-line description ("live URL, frame N (D dropped)").
  void frameTaken(const gw::Frame& frame, const QString& description);
  // A frame that arrived while the stream is held (it waits, and a newer one replaces it): what
  // a watch of the cell during a run perceives.
  void frameHeld(const gw::Frame& frame);
  // The stream's health for the sensor status: waiting, reconnecting, a refused message.
  void status(gw::document::Health health, const QString& reason);

 private:
  void onFrameReady();

  std::function<bool()> holds_;
  QString url_;
  std::unique_ptr<rosbridge::RosbridgeClient> rosbridge_;
  std::unique_ptr<foxglove::FoxgloveClient> foxglove_;
  std::unique_ptr<transport::LiveFrameSource> source_;
  int taken_ = 0;
};

}  // namespace gw::document

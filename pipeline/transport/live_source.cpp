#include "transport/live_source.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gw::transport {

LiveFrameSource::LiveFrameSource(LiveTopics topics, QObject* parent)
    : QObject(parent), topics_(std::move(topics)) {
  topics_.pairingWindow = std::max(1, topics_.pairingWindow);
}

std::string LiveFrameSource::topicsText() const {
  std::string s;
  if (!topics_.colourTopic.empty() && !topics_.depthTopic.empty())
    s += topics_.colourTopic + " + " + topics_.depthTopic;
  if (!topics_.cloudTopic.empty()) s += std::string(s.empty() ? "" : " ") + "cloud " + topics_.cloudTopic;
  if (!topics_.cameraInfoTopic.empty()) s += " (camera info " + topics_.cameraInfoTopic + ")";
  return s;
}

Result<Frame> LiveFrameSource::frame(int index) {
  if (!latest_) return makeError(describe() + ": no frame has arrived yet");
  if (index != 0)
    return makeError(describe() + ": frame " + std::to_string(index) +
                     " does not exist (a live source offers only its newest frame, 0)");
  return *latest_;
}

void LiveFrameSource::setBusy(bool busy) {
  busy_ = busy;
  if (busy_ || !pending_) return;
  latest_ = std::move(pending_);
  pending_.reset();
  emit frameReady();
}

void LiveFrameSource::takeImage(bool isColour, RosImage image) {
  const std::string& topic = isColour ? topics_.colourTopic : topics_.depthTopic;
  const int type = image.image.type();
  if (isColour && type != CV_8UC3 && type != CV_8UC1)
    return fail(topic + ": colour topic carries " + image.encoding + ", not a colour image");
  if (!isColour && type != CV_16UC1 && type != CV_32FC1)
    return fail(topic + ": depth topic carries " + image.encoding +
                ", not depth (16UC1 millimetres or 32FC1 metres)");
  auto& mine = isColour ? colours_ : depths_;
  auto& other = isColour ? depths_ : colours_;
  int best = -1;
  double bestDt = std::numeric_limits<double>::infinity();
  for (int i = 0; i < int(other.size()); ++i) {
    const double dt = std::abs(other[size_t(i)].header.stampS - image.header.stampS);
    if (dt <= topics_.pairToleranceS && dt < bestDt) best = i, bestDt = dt;
  }
  if (best < 0) {
    mine.push_back(std::move(image));
    while (int(mine.size()) > topics_.pairingWindow) mine.pop_front(), ++unpaired_;
    return;
  }
  const RosImage partner = std::move(other[size_t(best)]);
  // Older images than a pair that was made will not be paired any more: streams run forward.
  unpaired_ += std::uint64_t(best) + mine.size();
  other.erase(other.begin(), other.begin() + best + 1);
  mine.clear();
  if (isColour)
    pair(image, partner);
  else
    pair(partner, image);
}

void LiveFrameSource::pair(const RosImage& colour, const RosImage& depth) {
  const auto K = intrinsics();
  if (!K) {
    ++unpaired_;
    if (!warnedNoInfo_)
      emit statusLine(QString::fromStdString(
          describe() + ": waiting for camera info before colour and depth make a frame"));
    warnedNoInfo_ = true;
    return;
  }
  auto frame = rgbdFrame(colour, depth, *K, topics_.depthScale16U,
                         topics_.colourTopic + " + " + topics_.depthTopic);
  if (!frame) return fail(frame.error());
  offer(std::move(*frame));
}

void LiveFrameSource::takeCloud(const pcl::PCLPointCloud2& cloud, double stampS) {
  const auto K = intrinsics();
  auto frame = cloudFrame(cloud, K ? &*K : nullptr, topics_.cloudTopic);
  if (!frame) return fail(frame.error());
  frame->timestampS = stampS;
  offer(std::move(*frame));
}

void LiveFrameSource::offer(Frame frame) {
  frame.cameraToBase = topics_.cameraToBase;
  ++received_;
  if (sinceLastFrame_.isValid()) {
    const double dt = std::max<qint64>(1, sinceLastFrame_.restart()) / 1000.0;
    rateHz_ = rateHz_ > 0 ? 0.8 * rateHz_ + 0.2 / dt : 1.0 / dt;
  } else {
    sinceLastFrame_.start();
  }
  if (busy_) {
    if (pending_) ++dropped_;
    pending_ = std::move(frame);
    emit frameHeld(*pending_);
    return;
  }
  latest_ = std::move(frame);
  emit frameReady();
}

void LiveFrameSource::fail(const std::string& message) {
  ++errors_;
  lastError_ = QString::fromStdString(message);
  emit error(lastError_);
}

std::optional<Intrinsics> LiveFrameSource::intrinsics() const {
  if (cameraInfo_) return cameraInfo_;
  if (topics_.intrinsics.fx > 0 && topics_.intrinsics.fy > 0) return topics_.intrinsics;
  return std::nullopt;
}

}  // namespace gw::transport

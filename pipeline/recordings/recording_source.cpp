// Frames from a recording's topics (see the header).
#include "recordings/recording_source.h"

#include "core/numbers.h"
#include "core/text.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <numeric>

namespace gw::recordings {
namespace {

constexpr std::size_t kNoTopic = std::size_t(-1);
// More transforms than this in one recording are not read (the camera pose is then identity
// for frames past them): enough for minutes of tf at 100 Hz with a few frames each.
constexpr std::size_t kMaxTransformMessages = 200000;

bool isImage(MessageKind k) { return k == MessageKind::Image || k == MessageKind::CompressedImage; }

// Only topics in an encoding the codecs read are chosen by default.
bool decodable(const RecordedTopic& t) { return t.encoding == "ros1" || t.encoding == "cdr"; }

bool saysDepth(const std::string& topic) {
  return lower(topic).find("depth") != std::string::npos;
}

std::size_t findTopic(const Recording& r, const std::string& name) {
  for (std::size_t i = 0; i < r.topics().size(); ++i)
    if (r.topics()[i].info.topic == name) return i;
  return kNoTopic;
}

std::string topicList(const Recording& r) {
  std::string s;
  for (const auto& t : r.topics())
    s += (s.empty() ? "" : ", ") + t.info.topic + " (" + t.info.type + ")";
  return s;
}

Status checkAsked(const Recording& r, const std::string& name, const char* role,
                  bool (*accepts)(MessageKind), const char* wanted) {
  if (name.empty()) return {};
  const std::size_t i = findTopic(r, name);
  if (i == kNoTopic)
    return makeError(r.path() + ": no topic " + name + " for the " + role + " (topics: " +
                     topicList(r) + ")");
  if (!accepts(r.topics()[i].kind))
    return makeError(r.path() + ": " + name + " is " + r.topics()[i].info.type + ", not " + wanted +
                     " for the " + role);
  return {};
}

std::size_t commonPrefix(const std::string& a, const std::string& b) {
  std::size_t n = 0;
  while (n < a.size() && n < b.size() && a[n] == b[n]) ++n;
  return n;
}

// Message indices of a topic in time order.
std::vector<std::size_t> byTime(const RecordedTopic& t) {
  std::vector<std::size_t> order(t.timesNs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return t.timesNs[a] < t.timesNs[b]; });
  return order;
}

// The message of `t` nearest to `timeNs` (indices in time order), or kNoTopic when none.
std::size_t nearest(const RecordedTopic& t, const std::vector<std::size_t>& order,
                    std::int64_t timeNs) {
  auto it = std::lower_bound(order.begin(), order.end(), timeNs,
                             [&](std::size_t i, std::int64_t v) { return t.timesNs[i] < v; });
  std::size_t best = kNoTopic;
  std::int64_t bestGap = 0;
  for (auto c : {it, it == order.begin() ? order.end() : it - 1}) {
    if (c == order.end()) continue;
    const std::int64_t gap = std::llabs(t.timesNs[*c] - timeNs);
    if (best == kNoTopic || gap < bestGap) best = *c, bestGap = gap;
  }
  return best;
}

}  // namespace

Result<sensors::TopicChoice> chooseTopics(const Recording& r, const sensors::TopicChoice& asked) {
  auto imageKind = [](MessageKind k) { return isImage(k); };
  if (auto st = checkAsked(r, asked.rgb, "colour", imageKind, "an image"); !st) return Error{st.error()};
  if (auto st = checkAsked(r, asked.depth, "depth", imageKind, "an image"); !st) return Error{st.error()};
  if (auto st = checkAsked(r, asked.info, "camera info",
                           [](MessageKind k) { return k == MessageKind::CameraInfo; },
                           "sensor_msgs/CameraInfo");
      !st)
    return Error{st.error()};
  if (auto st = checkAsked(r, asked.cloud, "cloud",
                           [](MessageKind k) { return k == MessageKind::PointCloud2; },
                           "sensor_msgs/PointCloud2");
      !st)
    return Error{st.error()};
  sensors::TopicChoice c = asked;
  const bool wantsCloud = !asked.cloud.empty() && asked.rgb.empty() && asked.depth.empty();
  if (!wantsCloud) {
    // Raw images before compressed ones, then by name, so that the choice does not depend on
    // the order the recorder wrote its topics in.
    std::vector<const RecordedTopic*> images;
    for (const auto& t : r.topics())
      if (isImage(t.kind) && decodable(t)) images.push_back(&t);
    std::sort(images.begin(), images.end(), [](const RecordedTopic* a, const RecordedTopic* b) {
      return std::make_pair(a->kind != MessageKind::Image, a->info.topic) <
             std::make_pair(b->kind != MessageKind::Image, b->info.topic);
    });
    for (const RecordedTopic* image : images) {
      const RecordedTopic& t = *image;
      std::string& slot = saysDepth(t.info.topic) ? c.depth : c.rgb;
      if (slot.empty()) slot = t.info.topic;
    }
  }
  const bool rgbd = !wantsCloud && !c.rgb.empty() && !c.depth.empty();
  if (!rgbd) {
    c.rgb.clear(), c.depth.clear();
    if (c.cloud.empty())
      for (const auto& t : r.topics())
        if (t.kind == MessageKind::PointCloud2 && decodable(t) && c.cloud.empty()) c.cloud = t.info.topic;
    if (c.cloud.empty())
      return makeError(r.path() +
                       ": no colour and depth image topics and no PointCloud2 topic to make "
                       "frames from (topics: " +
                       topicList(r) + ")");
  } else {
    c.cloud.clear();
  }
  if (c.info.empty()) {
    const std::string& anchor = rgbd ? c.rgb : c.cloud;
    std::size_t best = 0;
    for (const auto& t : r.topics())
      if (t.kind == MessageKind::CameraInfo && decodable(t) &&
          (c.info.empty() || commonPrefix(t.info.topic, anchor) > best))
        c.info = t.info.topic, best = commonPrefix(t.info.topic, anchor);
  }
  if (rgbd && c.info.empty())
    return makeError(r.path() + ": colour " + c.rgb + " and depth " + c.depth +
                     " need a sensor_msgs/CameraInfo topic for the intrinsics, and the "
                     "recording has none");
  return c;
}

RecordingSource::RecordingSource(std::shared_ptr<Recording> recording, sensors::TopicChoice chosen)
    : rec_(std::move(recording)), chosen_(std::move(chosen)) {}

Result<std::unique_ptr<RecordingSource>> RecordingSource::create(
    std::shared_ptr<Recording> recording, const sensors::TopicChoice& asked) {
  auto chosen = chooseTopics(*recording, asked);
  if (!chosen) return Error{chosen.error()};
  std::unique_ptr<RecordingSource> source(new RecordingSource(std::move(recording), *chosen));
  if (auto st = source->plan(); !st) return Error{st.error()};
  return source;
}

Status RecordingSource::plan() {
  const Recording& r = *rec_;
  cloudMode_ = !chosen_.cloud.empty();
  mainTopic_ = findTopic(r, cloudMode_ ? chosen_.cloud : chosen_.rgb);
  depthTopic_ = cloudMode_ ? kNone : findTopic(r, chosen_.depth);
  infoTopic_ = chosen_.info.empty() ? kNone : findTopic(r, chosen_.info);
  const RecordedTopic& main = r.topics()[mainTopic_];
  // A colour and depth frame is back-projected with the camera info's K: without one (no
  // CameraInfo topic, or one with no message) there is no frame to make.
  if (!cloudMode_ && (infoTopic_ == kNone || r.topics()[infoTopic_].timesNs.empty()))
    return makeError(r.path() + ": " + chosen_.rgb + " and " + chosen_.depth + " have no camera info " +
                     (infoTopic_ == kNone ? std::string("topic (sensor_msgs/CameraInfo)")
                                          : "message (" + chosen_.info + " is empty)") +
                     ", so their pixels cannot be placed in 3D");
  const auto depthOrder = depthTopic_ == kNone ? std::vector<std::size_t>() : byTime(r.topics()[depthTopic_]);
  const auto infoOrder = infoTopic_ == kNone ? std::vector<std::size_t>() : byTime(r.topics()[infoTopic_]);
  const auto toleranceNs = std::int64_t(kPairToleranceS * 1e9);
  for (std::size_t i : byTime(main)) {
    Plan p;
    p.main = i;
    p.timeNs = main.timesNs[i];
    if (depthTopic_ != kNone) {
      p.depth = nearest(r.topics()[depthTopic_], depthOrder, p.timeNs);
      if (p.depth == kNoTopic ||
          std::llabs(r.topics()[depthTopic_].timesNs[p.depth] - p.timeNs) > toleranceNs)
        continue;
    }
    if (infoTopic_ != kNone) p.info = nearest(r.topics()[infoTopic_], infoOrder, p.timeNs);
    frames_.push_back(p);
  }
  if (frames_.empty())
    return makeError(r.path() + ": no message of " + chosen_.rgb + " has a message of " +
                     chosen_.depth + " within " + formatGeneral(kPairToleranceS * 1000) +
                     " ms of it, so no colour and depth pair makes a frame");
  return {};
}

std::string RecordingSource::describe() const {
  std::string topics = cloudMode_ ? "cloud " + chosen_.cloud
                                  : "colour " + chosen_.rgb + ", depth " + chosen_.depth;
  if (!chosen_.info.empty()) topics += ", camera info " + chosen_.info;
  return rec_->formatName() + " " + rec_->path() + " (" + topics + "; " +
         std::to_string(frames_.size()) + " frame" + (frames_.size() == 1 ? "" : "s") + ")";
}

double RecordingSource::frameRateHz() const {
  if (frames_.size() < 2) return 0;
  const double span = (frames_.back().timeNs - frames_.front().timeNs) * 1e-9;
  return span > 0 ? (frames_.size() - 1) / span : 0;
}

double RecordingSource::frameTimeS(int index) const {
  if (index < 0 || index >= frameCount()) return 0;
  return (frames_[std::size_t(index)].timeNs - frames_.front().timeNs) * 1e-9;
}

Result<Frame> RecordingSource::frame(int index) {
  if (index < 0 || index >= frameCount())
    return makeError(rec_->path() + ": frame " + std::to_string(index) + " does not exist (" +
                     std::to_string(frameCount()) + " frames)");
  std::lock_guard<std::mutex> lock(mutex_);
  return readFrame(frames_[std::size_t(index)]);
}

Result<Frame> RecordingSource::readFrame(const Plan& p) {
  auto read = [&](std::size_t topic, std::size_t i) -> Result<std::string> {
    return rec_->message(topic, i);
  };
  const RecordedTopic& main = rec_->topics()[mainTopic_];
  const std::string mainName = rec_->recordName(mainTopic_, p.main);
  std::optional<transport::RosCameraInfo> info;
  if (p.info != kNone) {
    auto bytes = read(infoTopic_, p.info);
    if (!bytes) return Error{bytes.error()};
    auto decoded = decodeCameraInfoMessage(rec_->topics()[infoTopic_].encoding, *bytes,
                                           rec_->recordName(infoTopic_, p.info));
    if (!decoded) return Error{decoded.error()};
    info = std::move(*decoded);
  }
  auto bytes = read(mainTopic_, p.main);
  if (!bytes) return Error{bytes.error()};
  Result<Frame> frame = makeError("no frame");
  std::string frameId;
  if (cloudMode_) {
    auto cloud = decodeCloudMessage(main.encoding, *bytes, mainName);
    if (!cloud) return Error{cloud.error()};
    frame = transport::cloudFrame(*cloud, info ? &info->K : nullptr, mainName);
    if (frame) frame->timestampS = cloud->header.stamp * 1e-6;
    frameId = cloud->header.frame_id;
  } else {
    auto colour = decodeImageMessage(main.encoding, main.kind == MessageKind::CompressedImage,
                                     *bytes, mainName);
    if (!colour) return Error{colour.error()};
    const RecordedTopic& depthTopic = rec_->topics()[depthTopic_];
    auto depthBytes = read(depthTopic_, p.depth);
    if (!depthBytes) return Error{depthBytes.error()};
    auto depth = decodeImageMessage(depthTopic.encoding,
                                    depthTopic.kind == MessageKind::CompressedImage, *depthBytes,
                                    rec_->recordName(depthTopic_, p.depth));
    if (!depth) return Error{depth.error()};
    frame = transport::rgbdFrame(*colour, *depth, info->K, transport::kRosDepthScale16U, mainName);
    frameId = colour->header.frameId;
  }
  if (!frame) return frame;
  auto pose = cameraToBase(frameId, frame->timestampS);
  if (!pose) return Error{pose.error()};
  frame->cameraToBase = *pose;
  frame->source = mainName;
  return frame;
}

Result<Eigen::Isometry3d> RecordingSource::cameraToBase(const std::string& frameId, double stampS) {
  if (!transforms_) {
    std::vector<Transform> all;
    std::size_t read = 0;
    for (std::size_t t = 0; t < rec_->topics().size(); ++t) {
      const RecordedTopic& topic = rec_->topics()[t];
      if (topic.kind != MessageKind::Transforms) continue;
      for (std::size_t i = 0; i < topic.timesNs.size() && read < kMaxTransformMessages; ++i, ++read) {
        auto bytes = rec_->message(t, i);
        if (!bytes) return Error{bytes.error()};
        auto edges = decodeTransformsMessage(topic.encoding, *bytes, rec_->recordName(t, i));
        if (!edges) return Error{edges.error()};
        all.insert(all.end(), edges->begin(), edges->end());
      }
    }
    std::stable_sort(all.begin(), all.end(),
                     [](const Transform& a, const Transform& b) { return a.stampS < b.stampS; });
    transforms_ = std::move(all);
  }
  // Walk up from the camera's frame: each step takes the latest edge to the current frame at or
  // before the frame's time (the earliest when all are later).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::string current = frameId;
  for (int depth = 0; depth < 64 && !current.empty(); ++depth) {
    const Transform* edge = nullptr;
    for (const auto& t : *transforms_) {
      if (t.child != current) continue;
      if (!edge || t.stampS <= stampS) edge = &t;
      if (t.stampS > stampS) break;
    }
    if (!edge) break;
    pose = edge->parentFromChild * pose;
    current = edge->parent;
  }
  return pose;
}

}  // namespace gw::recordings

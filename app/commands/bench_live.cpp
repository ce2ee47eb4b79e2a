// groundwork bench live: the workbench on a live rosbridge stream at sensor rate. A rosbridge v2
// peer in this process, on its own thread (a QWebSocketServer on 127.0.0.1), publishes the colour
// and depth images (16UC1, mm; as CBOR to a CBOR subscription, as rosbridge does) and the camera
// info of an organized PCD's frame at --rate Hz, each with its own stamp; the workbench
// (widgets/session/workbench.h, the same object the window drives) subscribes through its live input, perceives the newest frame whenever perception is
// free and drops the rest (document/live_input.h). Printed: the rate published and perceived,
// frames dropped (and how many before the 10th perceived frame, while perception warms up), and
// publish-to-markers latency (the publish call to the workbench holding the perceived scene with
// its markers), median and 95th percentile. Wall time: several threads work.
// With --window the workbench is the main window's, shown (an X display is needed), so the image
// and 3D docks draw every scene as `groundwork gui` does; the 3D view's pictures are counted.
#include "commands/bench.h"
#include "core/json_limits.h"
#include "commands/cli.h"
#include "commands/locations.h"

#include "bench/timing.h"
#include "core/encoding.h"
#include "perception/perception.h"
#include "transport/ros_messages.h"
#include "scene3d/scene_view.h"
#include "session/workbench.h"
#include "window/main_window.h"

#include <QApplication>
#include <QCoreApplication>
#include <QEventLoop>
#include <QHostAddress>
#include <QTemporaryDir>
#include <QThread>
#include <QTimer>
#include <QWebSocket>
#include <QWebSocketServer>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

namespace gw::app {

namespace {

using Clock = std::chrono::steady_clock;

// Frame k carries the stamp kStampBase + k seconds (always 7 digits, k < 9,000,000), so a
// perceived scene's stamp names the publish it came from.
constexpr double kStampBase = 1000000;

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// The peer: answers subscriptions and, once the colour topic is subscribed, publishes the three
// topics every tick. Lives on its own thread. Each topic's publish frame is written as text once;
// a tick only rewrites the 7 digits of its stamp's seconds, so the peer itself keeps up with the
// rate and what is measured is the workbench's side.
class Publisher : public QObject {
 public:
  Publisher(const std::vector<std::pair<std::string, nlohmann::json>>& topics, double rateHz, int frames,
            std::vector<std::atomic<std::int64_t>>& sentNs)
      : rateHz_(rateHz), frames_(frames), sentNs_(sentNs) {
    for (const auto& [topic, msg] : topics) {
      nlohmann::json m = msg;
      m["header"] = transport::encodeHeader(kStampBase, "camera_color_optical_frame");
      nlohmann::json frame = {{"op", "publish"}, {"topic", topic}, {"msg", m}};
      Message out;
      out.topic = topic;
      out.text = QString::fromStdString(dumpLenient(frame));
      out.stampAt = out.text.indexOf(QStringLiteral("\"sec\":%1").arg(qlonglong(kStampBase)));
      if (out.stampAt >= 0) out.stampAt += 6;  // past "sec":
      // The CBOR form rosbridge sends to a CBOR subscription: uint8[] data as bytes.
      if (m.contains("data") && m["data"].is_string())
        if (auto bytes = base64Decode(m["data"].get<std::string>()))
          frame["msg"]["data"] = nlohmann::json::binary(std::vector<std::uint8_t>(bytes->begin(), bytes->end()));
      const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(frame);
      out.cbor = QByteArray(reinterpret_cast<const char*>(cbor.data()), qsizetype(cbor.size()));
      // The key "sec", then the seconds as a 4-byte unsigned (1,000,000 + k always takes 4 bytes).
      const std::uint32_t base = std::uint32_t(kStampBase);
      const char key[] = {char(0x63), 's', 'e', 'c', char(0x1a), char(base >> 24), char(base >> 16 & 0xff),
                          char(base >> 8 & 0xff), char(base & 0xff)};
      out.cborStampAt = out.cbor.indexOf(QByteArray(key, sizeof key));
      if (out.cborStampAt >= 0) out.cborStampAt += 5;  // past the key and the integer's head
      messages_.push_back(std::move(out));
    }
  }

  quint16 start() {  // on the publisher's thread
    server_ = std::make_unique<QWebSocketServer>(QStringLiteral("bench"), QWebSocketServer::NonSecureMode);
    if (!server_->listen(QHostAddress::LocalHost, 0)) return 0;
    connect(server_.get(), &QWebSocketServer::newConnection, this, [this] {
      while (QWebSocket* s = server_->nextPendingConnection()) {
        client_ = s;
        connect(s, &QWebSocket::textMessageReceived, this, [this](const QString& text) { onText(text); });
      }
    });
    timer_ = std::make_unique<QTimer>();
    timer_->setTimerType(Qt::PreciseTimer);
    connect(timer_.get(), &QTimer::timeout, this, [this] { tick(); });
    return server_->serverPort();
  }
  void stop() {  // on the publisher's thread
    if (timer_) timer_->stop();
    if (server_) server_->close();
    timer_.reset();
    server_.reset();
  }
  int published() const { return published_.load(); }
  double publishMs() const { return published_ ? publishMsTotal_ / published_ : 0; }
  bool stampsFound() const {
    for (const auto& m : messages_)
      if (m.stampAt < 0 || m.cborStampAt < 0) return false;
    return true;
  }
  int cborTopics() const { return cborTopics_.load(); }

 private:
  struct Message {
    std::string topic;
    QString text;
    qsizetype stampAt = -1;  // the stamp's seconds: 7 digits
    QByteArray cbor;
    qsizetype cborStampAt = -1;  // the stamp's seconds: 4 bytes, big-endian
    bool asCbor = false;         // the topic was subscribed with CBOR compression
  };

  void onText(const QString& text) {
    const auto op = parseJsonOrDiscarded(text.toStdString(), "a rosbridge op");
    if (!op.is_object() || op.value("op", "") != "subscribe") return;
    const std::string topic = op.value("topic", "");
    for (auto& m : messages_)
      if (m.topic == topic) {
        m.asCbor = op.value("compression", "") == "cbor";
        if (m.asCbor) ++cborTopics_;
      }
    if (topic == "/camera/color/image_raw" && !timer_->isActive())
      timer_->start(std::max(1, int(std::lround(1000.0 / rateHz_))));
  }
  void tick() {
    const int k = published_.load();
    if (!client_ || k >= frames_) {
      timer_->stop();
      return;
    }
    const auto t0 = Clock::now();
    const QString secs = QString::number(qlonglong(kStampBase) + k);
    sentNs_[std::size_t(k)].store(nowNs());
    const std::uint32_t stamp = std::uint32_t(kStampBase) + std::uint32_t(k);
    for (auto& m : messages_) {
      if (m.asCbor) {
        for (int i = 0; i < 4; ++i) m.cbor[m.cborStampAt + i] = char(stamp >> (24 - 8 * i) & 0xff);
        client_->sendBinaryMessage(m.cbor);
        continue;
      }
      m.text.replace(m.stampAt, secs.size(), secs);
      client_->sendTextMessage(m.text);
    }
    client_->flush();
    publishMsTotal_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    published_.store(k + 1);
  }

  std::vector<Message> messages_;
  double rateHz_;
  int frames_;
  std::vector<std::atomic<std::int64_t>>& sentNs_;
  std::unique_ptr<QWebSocketServer> server_;
  std::unique_ptr<QTimer> timer_;
  QWebSocket* client_ = nullptr;
  std::atomic<int> published_{0};
  std::atomic<int> cborTopics_{0};
  double publishMsTotal_ = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::floor(q * double(v.size() - 1) + 0.5)))];
}

}  // namespace

int benchLive(int argc, char** argv) {
  (void)perception::retainFreedMemoryForStreams();  // as `groundwork gui` runs the workbench
  // The window needs a QApplication, which needs a display; known before the options are parsed.
  const bool windowAsked = std::any_of(argv, argv + argc, [](const char* a) { return std::strcmp(a, "--window") == 0; });
  std::unique_ptr<QCoreApplication> application;
  if (windowAsked) application = std::make_unique<QApplication>(argc, argv);
  else application = std::make_unique<QCoreApplication>(argc, argv);
  QCoreApplication* app = application.get();
  QCommandLineParser p;
  p.addOptions({{"pcd", "Organized colour PCD whose colour and depth are published.", "FILE",
                 QString::fromStdString(samplePcd())},
                {"rate", "Publish rate in Hz.", "HZ", "30"},
                {"seconds", "How long the stream runs.", "S", "10"},
                {"transport", "How the images travel: cbor (rosbridge's CBOR compression, raw bytes; "
                              "the workbench's default) or json (base64 text).", "cbor|json", "cbor"},
                {"window", "Show the main window (needs an X display): its image and 3D docks draw every "
                           "scene as in 'groundwork gui'."},
                {"out", "Also write the JSON line to this file.", "FILE", "bench_live.json"}});
  if (auto code = parseOrExit(p, argumentsOf(argc, argv),
                              "Benchmarks the workbench on a live rosbridge stream (rate, drops, latency)."))
    return *code;
  auto rate = number(p, "rate", 1, 120);
  if (!rate) return usage(rate.error());
  auto seconds = number(p, "seconds", 1, 600);
  if (!seconds) return usage(seconds.error());
  const int frames = int(std::lround(*rate * *seconds));
  const QString transport = p.value("transport");
  if (transport != "cbor" && transport != "json") return usage("--transport is cbor or json, not " + transport.toStdString());
  const bool withWindow = p.isSet("window");
  if (withWindow && !ui::renderingAvailable())
    return fail("bench live --window needs an X display: run it under xvfb-run -a -s \"-noreset -screen 0 1600x1200x24\"");

  auto frame = openFrame("pcd", {opt(p, "pcd")});
  if (!frame) return fail(frame.error());
  cv::Mat depthMm(frame->height(), frame->width(), CV_16UC1);
  for (int v = 0; v < frame->height(); ++v)
    for (int u = 0; u < frame->width(); ++u) {
      const float z = frame->xyz.at<cv::Vec3f>(v, u)[2];
      depthMm.at<std::uint16_t>(v, u) = std::isfinite(z) && z > 0 && z < 65 ? std::uint16_t(std::lround(z * 1000)) : 0;
    }
  auto colour = transport::encodeImage(frame->bgr, "bgr8", 0, "camera_color_optical_frame");
  if (!colour) return fail(colour.error());
  auto depth = transport::encodeImage(depthMm, "16UC1", 0, "camera_color_optical_frame");
  if (!depth) return fail(depth.error());
  const nlohmann::json info = transport::encodeCameraInfo(frame->K, 0, "camera_color_optical_frame");

  std::vector<std::atomic<std::int64_t>> sentNs(std::size_t(frames) + 1);
  QThread peerThread;
  Publisher publisher({{"/camera/color/camera_info", info},
                       {"/camera/color/image_raw", *colour},
                       {"/camera/aligned_depth_to_color/image_raw", *depth}},
                      *rate, frames, sentNs);
  if (!publisher.stampsFound()) return fail("bench live: the header's stamp was not found in the message text");
  publisher.moveToThread(&peerThread);
  peerThread.start();
  quint16 port = 0;
  QMetaObject::invokeMethod(&publisher, [&] { port = publisher.start(); }, Qt::BlockingQueuedConnection);
  if (port == 0) {
    peerThread.quit();
    peerThread.wait();
    return fail("bench live: cannot listen on 127.0.0.1");
  }

  QTemporaryDir scratch;
  ui::WorkbenchSettings settings = ui::defaultSettings();
  settings.archivePath.clear();
  settings.outboxFolder = scratch.path().toStdString() + "/outbox";
  std::unique_ptr<MainWindow> window;
  std::unique_ptr<ui::Workbench> headless;
  if (withWindow) {
    window = std::make_unique<MainWindow>(false);
    window->workbench().settings().set(settings);
    window->resize(1600, 1000);
    window->show();
    QCoreApplication::processEvents();
  } else {
    headless = std::make_unique<ui::Workbench>(settings);
  }
  ui::Workbench& workbench = window ? window->workbench() : *headless;
  ui::SceneView* view = window ? window->findChild<ui::SceneView*>(QStringLiteral("sceneView")) : nullptr;
  const int rendersBefore = view ? view->renders() : 0;
  std::vector<double> latencyMs, perceivedAtS;
  int withMarkers = 0;
  constexpr std::size_t kWarmUpFrames = 10;
  std::uint64_t droppedInWarmUp = 0;
  const auto start = Clock::now();
  QObject::connect(&workbench.scene(), &ui::SceneFacet::sceneChanged, app, [&](bool newFrame) {
    if (!newFrame || !workbench.scene().current()) return;
    const auto& scene = *workbench.scene().current();
    const long k = std::lround(scene.frame().timestampS - kStampBase);
    if (k < 0 || k >= frames) return;
    latencyMs.push_back(double(nowNs() - sentNs[std::size_t(k)].load()) / 1e6);
    perceivedAtS.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    for (const auto& m : scene.markers()) withMarkers += m.hasMarker() ? 1 : 0;
    // Drops while the first frames warm perception up (first allocations, caches) are told apart.
    if (latencyMs.size() == kWarmUpFrames && workbench.input().liveSource())
      droppedInWarmUp = workbench.input().liveSource()->framesDropped();
  });
  // What the sensor status said on the way (a lost link, a refused message), on stderr.
  int statusLines = 0;
  QString lastReason;
  QObject::connect(&workbench.statuses(), &ui::StatusFacet::statusChanged, app, [&](document::Component c) {
    if (c != document::Component::Sensor) return;
    const auto st = workbench.statuses().status(c);
    if (st.health == document::Health::Ok || st.reason == lastReason || st.reason.startsWith(QStringLiteral("perceiving")))
      return;
    lastReason = st.reason;
    if (++statusLines <= 20) std::fprintf(stderr, "sensor: %s\n", qPrintable(st.reason));
  });
  const QString url = QStringLiteral("ws://127.0.0.1:%1").arg(port);
  rosbridge::RosLiveSourceSettings topics;
  topics.cbor = transport == "cbor";
  if (auto st = workbench.input().openLive(url, topics); !st) {
    QMetaObject::invokeMethod(&publisher, [&] { publisher.stop(); }, Qt::BlockingQueuedConnection);
    peerThread.quit();
    peerThread.wait();
    return fail("bench live: " + st.error());
  }
  // Until every frame is published and received, and nothing is pending or being perceived any
  // more (or a generous limit, when frames were lost on the way).
  const double limitS = *seconds * 3 + 30;
  auto settled = [&] {
    const auto* live = workbench.input().liveSource();
    return publisher.published() >= frames && live && live->framesReceived() >= std::uint64_t(frames) &&
           !live->hasPending() && !workbench.input().perceiving();
  };
  int settledChecks = 0;
  QEventLoop wait;
  QTimer poll;  // the event loop sleeps between checks: a busy loop would take a core from the stream
  QObject::connect(&poll, &QTimer::timeout, app, [&] {
    settledChecks = settled() ? settledChecks + 1 : 0;
    if (settledChecks >= 5 || std::chrono::duration<double>(Clock::now() - start).count() > limitS) wait.quit();
  });
  poll.start(50);
  wait.exec();
  QMetaObject::invokeMethod(&publisher, [&] { publisher.stop(); }, Qt::BlockingQueuedConnection);
  peerThread.quit();
  peerThread.wait();

  const auto* live = workbench.input().liveSource();
  const std::size_t perceived = latencyMs.size();
  const int pictures = view ? view->renders() - rendersBefore : 0;
  // The perceived rate over the stream's span: from the first perceived scene to the last.
  const double spanS = perceived > 1 ? perceivedAtS.back() - perceivedAtS.front() : 0;
  nlohmann::json line = {{"bench", "live"},
                         {"rate_hz", *rate},
                         {"transport", transport.toStdString()},
                         {"topics_as_cbor", publisher.cborTopics()},
                         {"published", publisher.published()},
                         {"publish_ms", publisher.publishMs()},
                         {"received", live ? live->framesReceived() : 0},
                         {"dropped", live ? live->framesDropped() : 0},
                         {"dropped_in_first_10_perceived", droppedInWarmUp},
                         {"unpaired", live ? live->imagesUnpaired() : 0},
                         {"perceived", perceived},
                         {"perceived_hz", spanS > 0 ? double(perceived - 1) / spanS : 0.0},
                         {"latency_ms", bench::median(latencyMs)},
                         {"latency_p95_ms", percentile(latencyMs, 0.95)},
                         {"markers_per_scene", perceived ? double(withMarkers) / double(perceived) : 0.0},
                         {"window", withWindow},
                         {"view_pictures", pictures},
                         {"view_fps", spanS > 0 && view ? double(pictures) / spanS : 0.0},
                         {"target_hz", 30},
                         {"target_latency_ms", 50},
                         {"note", "the loop does not run: every drop is perception (or decoding) being slower "
                                  "than the stream"}};
  return bench::report(line, opt(p, "out")) ? 0 : 1;
}

}  // namespace gw::app

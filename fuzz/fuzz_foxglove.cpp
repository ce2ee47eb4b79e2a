// Foxglove WebSocket messages as a server sends them, through the client's handling (serverInfo,
// status, advertise, unadvertise, binary messageData) and the live source's decoding of the
// payloads (cdr, ros1 and json Image, CameraInfo and PointCloud2) into frames. The input is a
// sequence of records [tag u8][length u16 LE][bytes]: an odd tag is a binary message, an even one
// a text message; a record cut short is sent as it is. Before the records, four channels are
// advertised and subscribed, so subscription ids 1 to 4 reach the decoders. The client has no
// public way to take a message without a server, so it befriends gw::foxglove::FuzzAccess.
#include <QByteArray>
#include <QCoreApplication>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "foxglove/foxglove_client.h"
#include "foxglove/foxglove_protocol.h"
#include "foxglove/foxglove_source.h"

namespace gw::foxglove {

struct FuzzAccess {
  static void pretendConnected(FoxgloveClient& c) { c.state_ = FoxgloveClient::State::Connected; }
  static void text(FoxgloveClient& c, const std::string& t) { c.handleText(t); }
  static void binary(FoxgloveClient& c, const QByteArray& b) { c.handleBinary(b); }
};

}  // namespace gw::foxglove

namespace {

constexpr const char* kAdvertise = R"json({"op": "advertise", "channels": [
  {"id": 1, "topic": "/c", "encoding": "cdr", "schemaName": "sensor_msgs/msg/Image", "schema": ""},
  {"id": 2, "topic": "/d", "encoding": "ros1", "schemaName": "sensor_msgs/Image", "schema": ""},
  {"id": 3, "topic": "/i", "encoding": "json", "schemaName": "sensor_msgs/msg/CameraInfo", "schema": ""},
  {"id": 4, "topic": "/p", "encoding": "cdr", "schemaName": "sensor_msgs/msg/PointCloud2", "schema": ""}]})json";

void ensureApplication() {
  static int argc = 1;
  static char name[] = "fuzz_foxglove";
  static char* argv[] = {name, nullptr};
  if (!QCoreApplication::instance()) new QCoreApplication(argc, argv);  // a test has its own
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ensureApplication();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  (void)gw::foxglove::parseMessageData(input);

  gw::foxglove::FoxgloveClient client;
  gw::foxglove::FuzzAccess::pretendConnected(client);
  gw::transport::LiveTopics topics;
  topics.colourTopic = "/c", topics.depthTopic = "/d", topics.cameraInfoTopic = "/i";
  topics.cloudTopic = "/p";
  topics.pairToleranceS = 1e9;  // any colour pairs with any depth: the frame code runs too
  gw::foxglove::FoxgloveLiveSource source(client, topics);
  gw::foxglove::FuzzAccess::text(client, kAdvertise);
  if (source.subscribedTopics().size() != 4) __builtin_trap();  // the harness is broken

  std::size_t at = 0;
  while (at < size) {
    const std::uint8_t tag = data[at];
    std::size_t length = at + 3 <= size ? std::size_t(data[at + 1]) | std::size_t(data[at + 2]) << 8 : 0;
    const std::size_t begin = std::min(at + 3, size);
    length = std::min(length, size - begin);
    const std::string record(input.substr(begin, length));
    if (tag & 1)
      gw::foxglove::FuzzAccess::binary(client, QByteArray(record.data(), qsizetype(record.size())));
    else
      gw::foxglove::FuzzAccess::text(client, record);
    at = begin + length;
  }
  (void)source.frame(0);
  return 0;
}

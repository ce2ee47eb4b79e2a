#include "foxglove/foxglove_protocol.h"

#include "core/json_limits.h"

#include <nlohmann/json.hpp>

#include <cstring>

namespace gw::foxglove {
namespace {

using nlohmann::json;

std::string stringField(const json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::vector<std::string> stringList(const json& j, const char* key) {
  std::vector<std::string> out;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array()) return out;
  for (const auto& v : *it)
    if (v.is_string() && out.size() < 1000) out.push_back(v.get<std::string>());
  return out;
}

bool idOf(const json& v, std::uint64_t& id) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) return false;
  id = v.get<std::uint64_t>();
  return true;
}

// One advertised channel, or why it is unusable.
Result<Channel> channelOf(const json& c, std::size_t index) {
  const std::string where = "advertised channel " + std::to_string(index);
  if (!c.is_object()) return makeError(where + " is not an object");
  Channel ch;
  if (!c.contains("id") || !idOf(c["id"], ch.id)) return makeError(where + " has no numeric id");
  for (const char* key : {"topic", "encoding", "schemaName"})
    if (!c.contains(key) || !c[key].is_string())
      return makeError(where + " (id " + std::to_string(ch.id) + ") has no \"" + key + "\" text");
  ch.topic = c["topic"].get<std::string>();
  ch.encoding = c["encoding"].get<std::string>();
  ch.schemaName = c["schemaName"].get<std::string>();
  ch.schemaEncoding = stringField(c, "schemaEncoding");
  return ch;
}

}  // namespace

Result<ServerMessage> parseServerText(const std::string& text) {
  auto parsed = parseJsonBounded(text, "a text message");
  if (!parsed) return Error{parsed.error()};
  const json& j = *parsed;
  if (!j.is_object() || !j.contains("op") || !j["op"].is_string())
    return makeError("a JSON message without an \"op\"");
  ServerMessage m;
  m.op = j["op"].get<std::string>();
  if (m.op == "serverInfo") {
    m.kind = ServerMessage::Kind::ServerInfo;
    m.info.name = stringField(j, "name");
    m.info.capabilities = stringList(j, "capabilities");
    m.info.supportedEncodings = stringList(j, "supportedEncodings");
  } else if (m.op == "status") {
    m.kind = ServerMessage::Kind::Status;
    if (j.contains("level") && j["level"].is_number_integer()) m.statusLevel = j["level"].get<int>();
    m.statusText = stringField(j, "message");
  } else if (m.op == "advertise") {
    m.kind = ServerMessage::Kind::Advertise;
    if (!j.contains("channels") || !j["channels"].is_array())
      return makeError("an advertise without a \"channels\" list");
    if (j["channels"].size() > kMaxChannels)
      return makeError("an advertise of " + std::to_string(j["channels"].size()) + " channels");
    std::size_t index = 0;
    for (const auto& c : j["channels"]) {
      auto ch = channelOf(c, index++);
      if (ch)
        m.channels.push_back(std::move(*ch));
      else
        m.problems.push_back(ch.error());
    }
  } else if (m.op == "unadvertise") {
    m.kind = ServerMessage::Kind::Unadvertise;
    if (!j.contains("channelIds") || !j["channelIds"].is_array())
      return makeError("an unadvertise without a \"channelIds\" list");
    for (const auto& v : j["channelIds"]) {
      std::uint64_t id = 0;
      if (idOf(v, id) && m.channelIds.size() < kMaxChannels) m.channelIds.push_back(id);
    }
  }
  return m;
}

Result<MessageData> parseMessageData(std::string_view bytes) {
  constexpr std::size_t kHeader = 1 + 4 + 8;
  if (bytes.empty()) return makeError("an empty binary message");
  if (binaryOpcode(bytes) != std::uint8_t(BinaryOpcode::MessageData))
    return makeError("a binary message with opcode " + std::to_string(binaryOpcode(bytes)) +
                     ", not messageData (1)");
  if (bytes.size() < kHeader)
    return makeError("a binary messageData of " + std::to_string(bytes.size()) +
                     " bytes is truncated: its header alone is " + std::to_string(kHeader) +
                     " bytes (opcode, subscription id, log time)");
  MessageData m;
  // Little-endian on the wire, assembled byte by byte whatever the host.
  unsigned char b[12];
  std::memcpy(b, bytes.data() + 1, 12);
  m.subscriptionId = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
                     std::uint32_t(b[3]) << 24;
  for (int i = 7; i >= 0; --i) m.logTimeNs = m.logTimeNs << 8 | b[4 + i];
  m.payload = bytes.substr(kHeader);
  return m;
}

std::string subscribeText(const std::vector<std::pair<std::uint32_t, std::uint64_t>>& subscriptionToChannel) {
  json subs = json::array();
  for (const auto& [sub, channel] : subscriptionToChannel)
    subs.push_back({{"id", sub}, {"channelId", channel}});
  return dumpLenient(json{{"op", "subscribe"}, {"subscriptions", subs}});
}

std::string unsubscribeText(const std::vector<std::uint32_t>& subscriptionIds) {
  return dumpLenient(json{{"op", "unsubscribe"}, {"subscriptionIds", subscriptionIds}});
}

}  // namespace gw::foxglove

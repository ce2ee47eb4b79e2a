// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1, what foxglove_bridge serves)
// as a client reads and writes it, with no socket: the server's JSON messages (serverInfo,
// status, advertise, unadvertise) and its binary messageData parsed from untrusted bytes, and the
// client's subscribe / unsubscribe written. Sizes and counts are bounded; errors say what is wrong.
#pragma once

#include "core/result.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gw::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";
// More channels than this in one advertise are treated as corrupt.
constexpr std::size_t kMaxChannels = 100000;

struct Channel {
  std::uint64_t id = 0;
  std::string topic, encoding, schemaName, schemaEncoding;
};

struct ServerInfo {
  std::string name;
  std::vector<std::string> capabilities, supportedEncodings;
};

struct ServerMessage {
  enum class Kind { ServerInfo, Status, Advertise, Unadvertise, Other };
  Kind kind = Kind::Other;
  std::string op;
  ServerInfo info;                       // serverInfo
  int statusLevel = 0;                   // status: 0 info, 1 warning, 2 error
  std::string statusText;                // status
  std::vector<Channel> channels;         // advertise: the channels that were well formed
  std::vector<std::string> problems;     // advertise: why each other channel was left out
  std::vector<std::uint64_t> channelIds; // unadvertise
};

// A text message from the server; an error when it is not JSON or not a message of the protocol
// (no "op", or an advertise / unadvertise without its list).
Result<ServerMessage> parseServerText(const std::string& text);

enum class BinaryOpcode : std::uint8_t { MessageData = 0x01, Time = 0x02 };

struct MessageData {
  std::uint32_t subscriptionId = 0;
  std::uint64_t logTimeNs = 0;
  std::string_view payload;  // into the parsed bytes
};

// A binary message: the opcode of `bytes` (0 for an empty message).
inline std::uint8_t binaryOpcode(std::string_view bytes) {
  return bytes.empty() ? 0 : std::uint8_t(bytes[0]);
}
// opcode 0x01: subscription id (u32 LE), log time (u64 LE), payload. An error when the message
// is shorter than its 13 header bytes or carries another opcode.
Result<MessageData> parseMessageData(std::string_view bytes);

std::string subscribeText(const std::vector<std::pair<std::uint32_t, std::uint64_t>>& subscriptionToChannel);
std::string unsubscribeText(const std::vector<std::uint32_t>& subscriptionIds);

}  // namespace gw::foxglove

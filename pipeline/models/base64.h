// Base64 (RFC 4648, standard alphabet with padding): images travel to servers as base64, and a
// recorded reply that is not valid UTF-8 is stored as base64 so replay returns it byte for byte.
#pragma once

#include <optional>
#include <string>

namespace gw {

std::string base64Encode(const std::string& bytes);
// Accepts padded or unpadded input, ignores whitespace; nullopt for any other character.
std::optional<std::string> base64Decode(const std::string& text);
bool isValidUtf8(const std::string& text);

}  // namespace gw

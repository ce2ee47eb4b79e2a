// Byte encodings every stage shares: base64 (RFC 4648, standard alphabet, padded), done by
// OpenSSL's codec, for images sent to model servers, bytes in rosbridge JSON and recorded replies
// that are not text; and the UTF-8 validity check that decides which replies need it.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace gw {

std::string base64Encode(std::string_view bytes);
// Padded input, whitespace (line breaks included) ignored; nullopt for any other character, for
// data after the padding and for a length that does not end on a whole byte.
std::optional<std::string> base64Decode(std::string_view text);

// Well-formed UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool isValidUtf8(std::string_view text);

}  // namespace gw

// Byte encodings every stage shares: base64 (RFC 4648, standard alphabet, padded), done by
// OpenSSL's codec, for images sent to model servers, bytes in rosbridge JSON and recorded replies
// that are not text; and the UTF-8 validity check that decides which replies need it.
#pragma once

#include <cstddef>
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

// The longest start of `text` of at most `maxBytes` bytes that does not end inside a multi-byte
// UTF-8 character: every cut of outside text (an object name, a step description) goes through
// this, so a name of 199 'a' and an accented letter cut at 200 bytes loses the letter, not half
// of it. Bytes that are not UTF-8 to begin with are cut as they come.
std::string truncateUtf8(std::string_view text, std::size_t maxBytes);

}  // namespace gw

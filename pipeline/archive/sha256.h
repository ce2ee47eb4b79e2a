// SHA-256 (OpenSSL) of a byte string, for the image hashes the archive records.
#pragma once

#include <string>

namespace gw::archive {

std::string sha256Hex(const std::string& bytes);  // 64 lowercase hex digits

}  // namespace gw::archive

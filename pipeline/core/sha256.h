// SHA-256 (OpenSSL) of a byte string: image hashes in the archive, plan hashes in approvals.
#pragma once

#include <string>

namespace gw {

std::string sha256Hex(const std::string& bytes);  // 64 lowercase hex digits

}  // namespace gw

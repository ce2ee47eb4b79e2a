// Small text helpers every stage shares.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>

namespace gw {

// `s` with ASCII letters lower-cased (bytes of UTF-8 characters are left as they are).
inline std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace gw

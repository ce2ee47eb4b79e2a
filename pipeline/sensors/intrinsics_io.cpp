#include "sensors/intrinsics_io.h"
#include "core/numbers.h"

#include "core/files.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace gw {
namespace {

constexpr std::uint64_t kMaxIntrinsicsJsonBytes = 1 << 20;

Status checkValues(const Intrinsics& K, const std::string& what) {
  for (double x : {K.fx, K.fy, K.cx, K.cy})
    if (!std::isfinite(x)) return makeError(what + ": intrinsics must be finite numbers");
  if (K.fx <= 0 || K.fy <= 0) return makeError(what + ": focal lengths fx and fy must be positive");
  return {};
}

}  // namespace

Result<Intrinsics> parseIntrinsics(const std::string& text) {
  const std::string what = "intrinsics '" + text + "'";
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    const auto d = first == std::string::npos ? std::nullopt
                                              : parseDouble(std::string_view(item).substr(first, last - first + 1));
    if (!d && first != std::string::npos && namesNonFinite(std::string_view(item).substr(first, last - first + 1)))
      return makeError(what + ": intrinsics must be finite numbers, not '" + item + "'");
    if (!d) return makeError(what + ": '" + item + "' is not a number (expected fx,fy,cx,cy)");
    values.push_back(*d);
  }
  if (values.size() != 4)
    return makeError(what + ": expected 4 numbers fx,fy,cx,cy, got " +
                     std::to_string(values.size()));
  Intrinsics K;
  K.fx = values[0], K.fy = values[1], K.cx = values[2], K.cy = values[3];
  if (auto st = checkValues(K, what); !st) return Error{st.error()};
  return K;
}

Result<Intrinsics> loadIntrinsicsJson(const std::string& path) {
  auto text = readFile(path, kMaxIntrinsicsJsonBytes);
  if (!text) return Error{text.error()};
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    return makeError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) return makeError(path + ": expected a JSON object with intrinsic_matrix");
  const auto m = j.find("intrinsic_matrix");
  if (m == j.end() || !m->is_array() || m->size() != 9)
    return makeError(path +
                     ": 'intrinsic_matrix' must be an array of 9 numbers (column-major 3x3)");
  double a[9];
  for (size_t i = 0; i < 9; ++i) {
    if (!(*m)[i].is_number()) return makeError(path + ": 'intrinsic_matrix' holds a non-number");
    a[i] = (*m)[i].get<double>();
  }
  // Column-major: a[0]=K(0,0), a[4]=K(1,1), a[6]=K(0,2), a[7]=K(1,2), a[8]=K(2,2).
  if (a[1] != 0 || a[2] != 0 || a[3] != 0 || a[5] != 0 || a[8] != 1)
    return makeError(path +
                     ": 'intrinsic_matrix' is not a pinhole matrix without skew "
                     "([fx,0,0, 0,fy,0, cx,cy,1])");
  Intrinsics K;
  K.fx = a[0], K.fy = a[4], K.cx = a[6], K.cy = a[7];
  for (const char* key : {"width", "height"}) {
    const auto it = j.find(key);
    if (it == j.end()) continue;
    if (!it->is_number_integer() || it->get<long long>() <= 0 || it->get<long long>() > 100000)
      return makeError(path + ": '" + key + "' must be a positive integer");
    (std::string(key) == "width" ? K.width : K.height) = static_cast<int>(it->get<long long>());
  }
  if (auto st = checkValues(K, path); !st) return Error{st.error()};
  return K;
}

Status fitIntrinsicsToImage(Intrinsics& K, int width, int height, const std::string& imagePath) {
  if ((K.width != 0 && K.width != width) || (K.height != 0 && K.height != height))
    return makeError(imagePath + ": image is " + std::to_string(width) + "x" +
                     std::to_string(height) + " but the intrinsics are for " +
                     std::to_string(K.width) + "x" + std::to_string(K.height));
  K.width = width;
  K.height = height;
  return {};
}

}  // namespace gw

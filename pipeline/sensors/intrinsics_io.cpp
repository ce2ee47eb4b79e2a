// Intrinsics readers: "fx,fy,cx,cy" text, Open3D JSON and ROS camera_info YAML (yaml-cpp).
#include "sensors/intrinsics_io.h"
#include "core/json_limits.h"
#include "core/numbers.h"
#include "core/text.h"

#include "core/files.h"
#include "projection/distortion.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <vector>

namespace gw::sensors {
namespace {

constexpr std::uint64_t kMaxIntrinsicsJsonBytes = 1 << 20;

// camera_info YAML: a top-level key read as a scalar, or as a {rows, cols, data} matrix.
struct CameraInfoYaml {
  const YAML::Node& root;
  const std::string& path;

  Error error(const std::string& key, const std::string& problem) const {
    return makeError(path + ": key '" + key + "': " + problem);
  }
  Result<std::string> text(const std::string& key, bool required) const {
    const YAML::Node n = root[key];
    if (!n) return required ? Result<std::string>(makeError(path + ": missing key '" + key + "'")) : std::string();
    if (!n.IsScalar()) return error(key, "expected a single value");
    return n.Scalar();
  }
  Result<int> size(const std::string& key) const {
    auto t = text(key, true);
    if (!t) return Error{t.error()};
    const auto d = parseDouble(*t);
    if (!d || *d != std::floor(*d) || *d <= 0 || *d > 100000)
      return error(key, "expected a positive whole number of pixels, got '" + *t + "'");
    return static_cast<int>(*d);
  }
  // The data of a {rows, cols, data} matrix with the given shape (rows == 1 for a vector of any
  // length when cols is 0). Missing optional matrices give an empty vector.
  Result<std::vector<double>> matrix(const std::string& key, int rows, int cols, bool required) const {
    const YAML::Node n = root[key];
    if (!n) {
      if (required) return makeError(path + ": missing key '" + key + "'");
      return std::vector<double>();
    }
    if (!n.IsMap() || !n["data"] || !n["data"].IsSequence())
      return error(key, "expected a matrix {rows, cols, data: [...]}");
    std::vector<double> data;
    for (size_t i = 0; i < n["data"].size(); ++i) {
      const YAML::Node x = n["data"][i];
      const auto d = x.IsScalar() ? parseDouble(x.Scalar()) : std::nullopt;
      if (!d) return error(key, "data[" + std::to_string(i) + "] is not a finite number");
      data.push_back(*d);
    }
    double shape[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      const char* dim = i == 0 ? "rows" : "cols";
      const int want = i == 0 ? rows : cols;
      const YAML::Node d = n[dim];
      if (!d || !d.IsScalar() || !parseDouble(d.Scalar()))
        return error(key, std::string("missing or non-numeric '") + dim + "'");
      shape[i] = parseDouble(d.Scalar()).value_or(0);
      if (want > 0 && shape[i] != want)
        return error(key, std::string("'") + dim + "' is " + formatGeneral(shape[i]) + ", expected " +
                              std::to_string(want));
    }
    const double r = shape[0], c = shape[1];
    if (r * c != static_cast<double>(data.size()))
      return error(key, "holds " + std::to_string(data.size()) + " numbers but rows x cols is " +
                            formatGeneral(r * c));
    return data;
  }
};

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
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  const nlohmann::json j = std::move(parsed).value();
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

Result<Intrinsics> loadCameraInfoYaml(const std::string& path) {
  auto content = readFile(path, kMaxIntrinsicsJsonBytes);
  if (!content) return Error{content.error()};
  YAML::Node root;
  try {
    root = YAML::Load(*content);
  } catch (const YAML::Exception& e) {
    return makeError(path + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ": " + e.msg + ")");
  }
  if (!root.IsMap()) return makeError(path + ": expected a camera_info YAML mapping (image_width, camera_matrix, ...)");
  try {
    const CameraInfoYaml yaml{root, path};
    Intrinsics K;
    auto width = yaml.size("image_width");
    if (!width) return Error{width.error()};
    auto height = yaml.size("image_height");
    if (!height) return Error{height.error()};
    auto m = yaml.matrix("camera_matrix", 3, 3, true);
    if (!m) return Error{m.error()};
    const std::vector<double>& a = *m;  // row-major
    if (a[1] != 0 || a[3] != 0 || a[6] != 0 || a[7] != 0 || a[8] != 1)
      return makeError(path + ": key 'camera_matrix' is not a pinhole matrix without skew "
                              "([fx, 0, cx, 0, fy, cy, 0, 0, 1])");
    K.fx = a[0], K.fy = a[4], K.cx = a[2], K.cy = a[5], K.width = *width, K.height = *height;
    if (auto st = checkValues(K, path + ": key 'camera_matrix'"); !st) return Error{st.error()};
    auto model = yaml.text("distortion_model", false);
    if (!model) return Error{model.error()};
    auto d = yaml.matrix("distortion_coefficients", 1, 0, !model->empty());
    if (!d) return Error{d.error()};
    if (auto st = projection::setDistortion(K, *model, *d, path + ": key 'distortion_model'/'distortion_coefficients'"); !st)
      return Error{st.error()};
    if (auto r = yaml.matrix("rectification_matrix", 3, 3, false); !r) return Error{r.error()};
    if (auto p = yaml.matrix("projection_matrix", 3, 4, false); !p) return Error{p.error()};
    return K;
  } catch (const YAML::Exception& e) {
    return makeError(path + ": unexpected camera_info layout (" + e.msg + ")");
  }
}

Result<Intrinsics> loadIntrinsicsFile(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".yaml" || ext == ".yml") return loadCameraInfoYaml(path);
  return loadIntrinsicsJson(path);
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

}  // namespace gw::sensors

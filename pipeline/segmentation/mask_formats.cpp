// Readers of COCO-style JSON masks (RLE and polygons) and of folders of one PNG per object.
#include "segmentation/mask_formats.h"

#include "core/files.h"
#include "core/json_limits.h"
#include "core/text.h"

#include "core/image_codecs.h"
#include "core/image_precheck.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace gw::segmentation {
namespace {

using json = nlohmann::json;

constexpr std::uint64_t kMaxCocoBytes = 256ull << 20;
constexpr size_t kMaxObjects = 1000;

std::string annotationWhere(const std::string& path, size_t i) {
  return path + ": annotations[" + std::to_string(i) + "]";
}

Result<cv::Mat> rleMask(const json& rle, int width, int height, const std::string& where) {
  const auto size = rle.find("size");
  if (size == rle.end() || !size->is_array() || size->size() != 2 || !(*size)[0].is_number_integer() ||
      !(*size)[1].is_number_integer())
    return makeError(where + ": segmentation.size must be [height, width]");
  const int h = (*size)[0].get<int>(), w = (*size)[1].get<int>();
  if (h != height || w != width)
    return makeError(where + ": mask is " + std::to_string(w) + "x" + std::to_string(h) + " but the frame is " +
                     std::to_string(width) + "x" + std::to_string(height));
  const auto counts = rle.find("counts");
  if (counts == rle.end()) return makeError(where + ": segmentation has no counts");
  std::vector<std::uint32_t> runs;
  if (counts->is_string()) {
    auto decoded = decodeCocoCountsString(counts->get<std::string>());
    if (!decoded) return makeError(where + ": segmentation.counts: " + decoded.error());
    runs = std::move(*decoded);
  } else if (counts->is_array()) {
    for (const auto& c : *counts) {
      if (!c.is_number_unsigned()) return makeError(where + ": segmentation.counts must hold non-negative integers");
      runs.push_back(c.get<std::uint32_t>());
    }
  } else {
    return makeError(where + ": segmentation.counts must be a string (compressed RLE) or a list of run lengths");
  }
  auto mask = decodeCocoRle(runs, h, w);
  if (!mask) return makeError(where + ": " + mask.error());
  return mask;
}

Result<cv::Mat> polygonMask(const json& polygons, int width, int height, const std::string& where) {
  cv::Mat mask(height, width, CV_8U, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> rings;
  for (size_t p = 0; p < polygons.size(); ++p) {
    const json& poly = polygons[p];
    if (!poly.is_array() || poly.size() < 6 || poly.size() % 2 != 0)
      return makeError(where + ": segmentation[" + std::to_string(p) +
                       "] must be a polygon [x1, y1, x2, y2, ...] of at least 3 points");
    std::vector<cv::Point> ring;
    for (size_t i = 0; i < poly.size(); i += 2) {
      if (!poly[i].is_number() || !poly[i + 1].is_number())
        return makeError(where + ": segmentation[" + std::to_string(p) + "] holds a non-number");
      const double x = poly[i].get<double>(), y = poly[i + 1].get<double>();
      if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1e6 || std::abs(y) > 1e6)
        return makeError(where + ": segmentation[" + std::to_string(p) + "] holds a coordinate out of range");
      ring.emplace_back(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
    }
    rings.push_back(std::move(ring));
  }
  cv::fillPoly(mask, rings, cv::Scalar(255));
  return mask;
}

// The image entry whose annotations are read, or -1 for all (one image or none listed).
Result<long long> chosenImage(const json& doc, const std::string& path, const std::string& imageFile) {
  const auto images = doc.find("images");
  if (images == doc.end() || !images->is_array() || images->size() <= 1) return -1LL;
  const std::string wanted = std::filesystem::path(imageFile).filename().string();
  for (const auto& im : *images)
    if (im.is_object() && im.contains("file_name") && im["file_name"].is_string() && im.contains("id") &&
        im["id"].is_number_integer() &&
        std::filesystem::path(im["file_name"].get<std::string>()).filename().string() == wanted)
      return im["id"].get<long long>();
  return makeError(path + ": lists " + std::to_string(images->size()) + " images and none has file_name '" +
                   wanted + "'");
}

// Names made unique: "cup", "cup_2", "cup_3".
void makeNamesUnique(std::vector<NamedMask>& masks) {
  std::map<std::string, int> seen;
  for (auto& m : masks) {
    const int n = ++seen[m.name];
    if (n > 1) m.name += "_" + std::to_string(n);
  }
}

}  // namespace

Result<std::vector<std::uint32_t>> decodeCocoCountsString(const std::string& counts) {
  std::vector<std::uint32_t> out;
  std::vector<long long> values;
  size_t p = 0;
  while (p < counts.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= counts.size()) return makeError("compressed RLE ends inside a number");
      const int c = static_cast<unsigned char>(counts[p]) - 48;
      if (c < 0 || c > 63) return makeError("compressed RLE holds a character outside '0'..'o'");
      if (k >= 7) return makeError("compressed RLE holds a number too long");
      x |= static_cast<long long>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p, ++k;
      if (!more && (c & 0x10)) x -= 1LL << (5 * k);  // the last group's top bit is the sign
    }
    if (values.size() > 2) x += values[values.size() - 2];
    if (x < 0 || x > 0xffffffffLL) return makeError("compressed RLE decodes to a negative or huge run");
    values.push_back(x);
    out.push_back(static_cast<std::uint32_t>(x));
  }
  return out;
}

Result<cv::Mat> decodeCocoRle(const std::vector<std::uint32_t>& counts, int height, int width) {
  const std::uint64_t total = std::uint64_t(height) * std::uint64_t(width);
  std::uint64_t sum = 0;
  for (auto c : counts) sum += c;
  if (sum != total)
    return makeError("run lengths add up to " + std::to_string(sum) + " pixels, the mask has " + std::to_string(total));
  // Column-major: decode into a width x height image, then transpose.
  cv::Mat transposed(width, height, CV_8U, cv::Scalar(0));
  std::uint64_t at = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (i % 2 == 1) std::fill_n(transposed.data + at, counts[i], std::uint8_t(255));
    at += counts[i];
  }
  return cv::Mat(transposed.t());
}

Result<std::vector<NamedMask>> readCocoMasks(const std::string& path, int width, int height,
                                             const std::string& imageFile) {
  auto text = readFile(path, kMaxCocoBytes);
  if (!text) return Error{text.error()};
  auto parsed = parseJsonBounded(*text, path);
  if (!parsed) return Error{parsed.error()};
  const json& doc = *parsed;
  const json* annotations = &doc;
  if (doc.is_object()) {
    const auto a = doc.find("annotations");
    if (a == doc.end()) return makeError(path + ": a COCO file needs 'annotations' (or is a list of them)");
    annotations = &*a;
  }
  if (!annotations->is_array()) return makeError(path + ": 'annotations' must be a list");
  if (annotations->size() > kMaxObjects)
    return makeError(path + ": " + std::to_string(annotations->size()) + " annotations, more than " +
                     std::to_string(kMaxObjects));
  std::map<long long, std::string> categories;
  if (doc.is_object() && doc.contains("categories") && doc["categories"].is_array())
    for (const auto& c : doc["categories"])
      if (c.is_object() && c.contains("id") && c["id"].is_number_integer() && c.contains("name") && c["name"].is_string())
        categories[c["id"].get<long long>()] = c["name"].get<std::string>();
  auto image = doc.is_object() ? chosenImage(doc, path, imageFile) : Result<long long>(-1LL);
  if (!image) return Error{image.error()};

  std::vector<NamedMask> out;
  for (size_t i = 0; i < annotations->size(); ++i) {
    const json& a = (*annotations)[i];
    const std::string where = annotationWhere(path, i);
    if (!a.is_object()) return makeError(where + ": expected an object");
    if (*image >= 0 && (!a.contains("image_id") || a["image_id"] != *image)) continue;
    const auto seg = a.find("segmentation");
    if (seg == a.end()) return makeError(where + ": missing key 'segmentation'");
    Result<cv::Mat> mask = seg->is_object()  ? rleMask(*seg, width, height, where)
                           : seg->is_array() ? polygonMask(*seg, width, height, where)
                                             : Result<cv::Mat>(makeError(where + ": 'segmentation' must be an RLE object or a list of polygons"));
    if (!mask) return Error{mask.error()};
    NamedMask m;
    m.mask = *mask;
    for (const char* key : {"name", "label"})
      if (m.name.empty() && a.contains(key) && a[key].is_string()) m.name = a[key].get<std::string>();
    if (m.name.empty() && a.contains("category_id") && a["category_id"].is_number_integer()) {
      const auto c = categories.find(a["category_id"].get<long long>());
      if (c != categories.end()) m.name = c->second;
    }
    if (m.name.empty()) m.name = "object_" + std::to_string(out.size() + 1);
    out.push_back(std::move(m));
  }
  if (out.empty()) return makeError(path + ": no annotation for this image");
  makeNamesUnique(out);
  return out;
}

cv::Mat readMaskImage(const std::string& path, bool grey) {
  try {
    return gw::image::imread(path, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return cv::Mat();
  }
}

Result<std::vector<NamedMask>> readMaskFolder(const std::string& folder, int width, int height) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::set<fs::path> files;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string ext = lower(it->path().extension().string());
    if (ext == ".png" && it->is_regular_file()) files.insert(it->path());
    if (files.size() > kMaxObjects) return makeError(folder + ": more than " + std::to_string(kMaxObjects) + " mask files");
  }
  if (ec) return makeError(folder + ": cannot list the folder (" + ec.message() + ")");
  if (files.empty()) return makeError(folder + ": no .png mask in the folder (expected one PNG per object)");
  std::vector<NamedMask> out;
  for (const auto& file : files) {
    const std::string path = file.string();
    if (auto st = checkReadableFile(path); !st) return Error{st.error()};
    if (auto why = gw::image::precheckImageFile(path); !why.empty()) return makeError(path + ": " + why);
    const cv::Mat raw = readMaskImage(path, true);
    if (raw.empty()) return makeError(path + ": not a readable PNG mask");
    if (raw.cols != width || raw.rows != height)
      return makeError(path + ": mask is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                       " but the frame is " + std::to_string(width) + "x" + std::to_string(height));
    out.push_back({file.stem().string(), raw > 0});
  }
  return out;
}

}  // namespace gw::segmentation

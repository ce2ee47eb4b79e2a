#include "core/image_codecs.h"

#include "core/image_precheck.h"
#include "core/png_codec.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <system_error>

#ifndef GW_IMAGE_CODECS_MODULE
#define GW_IMAGE_CODECS_MODULE ""
#endif

namespace gw::image {
namespace {

namespace fs = std::filesystem;

// Installed: P/lib/groundwork/ beside P/bin; else the build folder's module.
const Codecs* load() {
  static const Codecs* codecs = nullptr;
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<std::string> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back((exe.parent_path() / ".." / "lib" / "groundwork" / "libgw_image_codecs.so").lexically_normal().string());
    candidates.emplace_back(GW_IMAGE_CODECS_MODULE);
    std::string tried;
    for (const auto& c : candidates) {
      if (c.empty() || !fs::is_regular_file(c, ec)) continue;
      void* handle = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        tried += std::string(tried.empty() ? "" : "; ") + ::dlerror();
        continue;
      }
      using Entry = const Codecs* (*)();
      void* symbol = ::dlsym(handle, "gw_image_codecs");
      Entry entry = nullptr;
      std::memcpy(&entry, &symbol, sizeof entry);  // POSIX: dlsym's object pointer is the function
      const Codecs* found = entry ? entry() : nullptr;
      if (found && found->version == kCodecsVersion) {
        codecs = found;
        return;
      }
      tried += std::string(tried.empty() ? "" : "; ") + c + ": not Groundwork's image module of this version";
    }
    std::fprintf(stderr, "groundwork: cannot read or write images: no image module (looked for %s and %s%s%s)\n",
                 candidates.front().c_str(), GW_IMAGE_CODECS_MODULE, tried.empty() ? "" : ": ", tried.c_str());
  });
  return codecs;
}

bool isPngName(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext == ".png" || ext == "png";
}

// PNG files are read and written by png_codec.h without the module (its 139 libraries and about
// 150 ms); the module gets what that declines and every other format.
std::optional<cv::Mat> readPng(const std::string& path, int flags) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[8] = {};
  if (!in.read(reinterpret_cast<char*>(head), sizeof head) || !png::isPng(head, sizeof head)) return std::nullopt;
  std::vector<unsigned char> bytes(head, head + sizeof head);
  bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return png::decode(bytes.data(), bytes.size(), flags);
}

}  // namespace

// Every image is judged by its header before a decoder allocates what the header declares
// (image_precheck.h); a refused one reads as nothing, as a file no decoder takes.
cv::Mat imread(const std::string& path, int flags) {
  if (!precheckImageFile(path).empty()) return cv::Mat();
  if (auto png = readPng(path, flags)) return *png;
  const Codecs* c = load();
  return c ? c->imread(path, flags) : cv::Mat();
}

bool imwrite(const std::string& path, cv::InputArray image, const std::vector<int>& params) {
  if (isPngName(fs::path(path).extension().string())) {
    if (auto file = png::encode(image.getMat(), params)) {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(file->data()), std::streamsize(file->size()));
      return bool(out.flush());
    }
  }
  const Codecs* c = load();
  return c && c->imwrite(path, image, params);
}

cv::Mat imdecode(cv::InputArray bytes, int flags) {
  const cv::Mat buffer = bytes.getMat();
  if (!buffer.isContinuous() || buffer.depth() != CV_8U) return cv::Mat();  // not bytes: nothing decodes it
  if (buffer.empty() || !precheckImageBytes(buffer.ptr<unsigned char>(), buffer.total() * buffer.elemSize()).empty())
    return cv::Mat();
  if (auto png = png::decode(buffer.ptr<unsigned char>(), buffer.total() * buffer.elemSize(), flags)) return *png;
  const Codecs* c = load();
  return c ? c->imdecode(bytes, flags) : cv::Mat();
}

bool imencode(const std::string& ext, cv::InputArray image, std::vector<uchar>& bytes, const std::vector<int>& params) {
  if (isPngName(ext)) {
    if (auto file = png::encode(image.getMat(), params)) {
      bytes = std::move(*file);
      return true;
    }
  }
  const Codecs* c = load();
  return c && c->imencode(ext, image, bytes, params);
}

}  // namespace gw::image

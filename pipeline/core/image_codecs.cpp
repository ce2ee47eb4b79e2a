#include "core/image_codecs.h"

#include <dlfcn.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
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

}  // namespace

cv::Mat imread(const std::string& path, int flags) {
  const Codecs* c = load();
  return c ? c->imread(path, flags) : cv::Mat();
}

bool imwrite(const std::string& path, cv::InputArray image, const std::vector<int>& params) {
  const Codecs* c = load();
  return c && c->imwrite(path, image, params);
}

cv::Mat imdecode(cv::InputArray bytes, int flags) {
  const Codecs* c = load();
  return c ? c->imdecode(bytes, flags) : cv::Mat();
}

bool imencode(const std::string& ext, cv::InputArray image, std::vector<uchar>& bytes, const std::vector<int>& params) {
  const Codecs* c = load();
  return c && c->imencode(ext, image, bytes, params);
}

}  // namespace gw::image

#include "sensors/cloud_blob.h"

#include <cstring>

namespace gw::sensors {
namespace {

using pcl::PCLPointField;

const PCLPointField* findField(const pcl::PCLPointCloud2& blob, const char* name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
}

Status checkField(const PCLPointField* f, std::uint32_t pointStep, bool colour,
                  const std::string& path) {
  const std::uint32_t size = colour ? 4 : (f->datatype == PCLPointField::FLOAT64 ? 8 : 4);
  const bool typeOk =
      colour ? (f->datatype == PCLPointField::FLOAT32 || f->datatype == PCLPointField::UINT32 ||
                f->datatype == PCLPointField::INT32)
             : (f->datatype == PCLPointField::FLOAT32 || f->datatype == PCLPointField::FLOAT64);
  if (!typeOk || f->count > 1)
    return makeError(path + ": field '" + f->name + "' has an unsupported type or count");
  if (std::uint64_t(f->offset) + size > pointStep)
    return makeError(path + ": field '" + f->name + "' lies outside the point record (corrupt)");
  return {};
}

float realAt(const std::uint8_t* point, const PCLPointField* f) {
  if (f->datatype == PCLPointField::FLOAT64) {
    double d;
    std::memcpy(&d, point + f->offset, sizeof d);
    return static_cast<float>(d);
  }
  float x;
  std::memcpy(&x, point + f->offset, sizeof x);
  return x;
}

}  // namespace

Result<CloudColumns> extractCloud(const pcl::PCLPointCloud2& blob, bool needColour,
                                  const std::string& path) {
  const PCLPointField* axes[3] = {findField(blob, "x"), findField(blob, "y"), findField(blob, "z")};
  if (!axes[0] || !axes[1] || !axes[2]) return makeError(path + ": cloud has no x y z fields");
  const PCLPointField* rgb =
      findField(blob, "rgb") ? findField(blob, "rgb") : findField(blob, "rgba");
  if (needColour && !rgb) return makeError(path + ": cloud has no rgb or rgba field");
  for (const auto* f : axes)
    if (auto st = checkField(f, blob.point_step, false, path); !st) return Error{st.error()};
  if (needColour)
    if (auto st = checkField(rgb, blob.point_step, true, path); !st) return Error{st.error()};
  const std::uint64_t n = std::uint64_t(blob.width) * blob.height;
  if (n == 0) return makeError(path + ": empty cloud (0 points)");
  if (std::uint64_t(blob.row_step) < std::uint64_t(blob.width) * blob.point_step ||
      std::uint64_t(blob.row_step) * blob.height > blob.data.size())
    return makeError(path + ": point data is shorter than the declared " +
                     std::to_string(blob.width) + "x" + std::to_string(blob.height) +
                     " points (truncated or corrupt)");
  CloudColumns out;
  out.width = blob.width, out.height = blob.height;
  out.xyz.resize(n);
  if (needColour) out.bgr.resize(n);
  for (std::uint32_t r = 0; r < blob.height; ++r) {
    for (std::uint32_t c = 0; c < blob.width; ++c) {
      const std::uint8_t* p =
          blob.data.data() + std::uint64_t(r) * blob.row_step + std::uint64_t(c) * blob.point_step;
      const std::size_t i = std::size_t(r) * blob.width + c;
      out.xyz[i] = {realAt(p, axes[0]), realAt(p, axes[1]), realAt(p, axes[2])};
      if (!needColour) continue;
      std::uint32_t packed;
      std::memcpy(&packed, p + rgb->offset, sizeof packed);
      out.bgr[i] = cv::Vec3b(packed & 0xff, (packed >> 8) & 0xff, (packed >> 16) & 0xff);
    }
  }
  return out;
}


}  // namespace gw::sensors

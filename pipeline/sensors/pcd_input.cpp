#include "sensors/pcd_input.h"
#include "core/numbers.h"

#include "sensors/cloud_blob.h"

#include <cmath>
#include <limits>

namespace gw::sensors {
namespace {

// A point cloud larger than this is corrupt or not a camera frame.
constexpr std::uint64_t kMaxCloudBytes = 1ull << 30;

std::string fieldList(const pcl::PCLPointCloud2& cloud) {
  std::string s;
  for (const auto& f : cloud.fields) s += (s.empty() ? "" : " ") + f.name;
  return s.empty() ? "none" : s;
}

bool hasField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return true;
  return false;
}

// What an organized colour cloud needs, checked on the header before any point is read.
Status checkOrganizedHeader(const std::string& path, const pcl::PCLPointCloud2& header) {
  if (!hasField(header, "x") || !hasField(header, "y") || !hasField(header, "z"))
    return makeError(path + ": PCD has no x y z fields (fields: " + fieldList(header) + ")");
  if (!hasField(header, "rgb") && !hasField(header, "rgba"))
    return makeError(path + ": PCD has no rgb or rgba field, a colour cloud is needed (fields: " +
                     fieldList(header) + ")");
  if (std::uint64_t(header.width) * header.height == 0)
    return makeError(path + ": empty cloud (0 points)");
  if (header.height <= 1)
    return makeError(path + ": cloud is not organized (width " + std::to_string(header.width) +
                     ", height " + std::to_string(header.height) +
                     "): an organized cloud with one point per pixel is needed");
  return {};
}

}  // namespace

Result<IntrinsicsFit> recoverIntrinsics(const cv::Mat& xyz, const std::string& what) {
  CV_Assert(xyz.type() == CV_32FC3);
  // Two passes (means, then centred sums) keep the fit exact to round-off at 300k points.
  double n = 0, ma = 0, mb = 0, mu = 0, mv = 0;
  auto forValid = [&](auto&& fn) {
    for (int v = 0; v < xyz.rows; ++v)
      for (int u = 0; u < xyz.cols; ++u) {
        const cv::Vec3f& p = xyz.at<cv::Vec3f>(v, u);
        if (p[2] > 0 && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))
          fn(double(p[0]) / p[2], double(p[1]) / p[2], double(u), double(v));
      }
  };
  forValid(
      [&](double a, double b, double u, double v) { n += 1, ma += a, mb += b, mu += u, mv += v; });
  if (n < kMinPointsForIntrinsics)
    return makeError(what + ": only " + std::to_string(static_cast<long>(n)) +
                     " points have depth; at least " + std::to_string(kMinPointsForIntrinsics) +
                     " are needed to recover the intrinsics");
  ma /= n, mb /= n, mu /= n, mv /= n;
  double saa = 0, sau = 0, sbb = 0, sbv = 0;
  forValid([&](double a, double b, double u, double v) {
    saa += (a - ma) * (a - ma), sau += (a - ma) * (u - mu);
    sbb += (b - mb) * (b - mb), sbv += (b - mb) * (v - mv);
  });
  if (!(saa > 0) || !(sbb > 0))
    return makeError(what +
                     ": the valid points do not spread over the image, cannot recover "
                     "the intrinsics");
  IntrinsicsFit fit;
  fit.K.fx = sau / saa, fit.K.cx = mu - fit.K.fx * ma;
  fit.K.fy = sbv / sbb, fit.K.cy = mv - fit.K.fy * mb;
  fit.K.width = xyz.cols, fit.K.height = xyz.rows;
  fit.points = static_cast<int>(n);
  if (!(fit.K.fx > 0) || !(fit.K.fy > 0))
    return makeError(what + ": the points do not follow a pinhole camera (recovered fx " +
                     formatGeneral(fit.K.fx) + ", fy " + formatGeneral(fit.K.fy) + ")");
  double sse = 0;
  forValid([&](double a, double b, double u, double v) {
    const double du = fit.K.fx * a + fit.K.cx - u, dv = fit.K.fy * b + fit.K.cy - v;
    sse += du * du + dv * dv;
  });
  fit.rmsPx = std::sqrt(sse / n);
  return fit;
}

Result<Frame> loadOrganizedPcd(const std::string& path) {
  auto header = readPcdHeader(path, kMaxCloudBytes);
  if (!header) return Error{header.error()};
  if (auto st = checkOrganizedHeader(path, *header); !st) return Error{st.error()};
  auto blob = readPcdBlob(path, kMaxCloudBytes);
  if (!blob) return Error{blob.error()};
  auto cloud = extractCloud(*blob, true, path);
  if (!cloud) return Error{cloud.error()};
  if (cloud->height <= 1 || cloud->width != header->width)
    return makeError(path + ": point data does not match the organized header (corrupt)");
  return organizedCloudFrame(*cloud, true, path);
}

Result<Frame> organizedCloudFrame(const CloudColumns& cloud, bool colour, const std::string& what) {
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  Frame frame;
  frame.bgr = cv::Mat(h, w, CV_8UC3, cv::Scalar::all(128));
  frame.xyz = cv::Mat(h, w, CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      const Eigen::Vector3f& p = cloud.xyz[i];
      if (colour) frame.bgr.at<cv::Vec3b>(v, u) = cloud.bgr[i];
      const bool valid = p.allFinite() && p.z() > 0;
      frame.xyz.at<cv::Vec3f>(v, u) =
          valid ? cv::Vec3f(p.x(), p.y(), p.z()) : cv::Vec3f(nan, nan, nan);
    }
  }
  auto fit = recoverIntrinsics(frame.xyz, what);
  if (!fit) return Error{fit.error()};
  frame.K = fit->K;
  frame.source = what;
  return frame;
}

}  // namespace gw::sensors

#include "document/prompt_image.h"

#include "core/image_codecs.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <vector>

namespace gw::document {

Result<ImageFormat> parseImageFormat(const std::string& text) {
  if (text == "png") return ImageFormat::Png;
  if (text == "jpeg" || text == "jpg") return ImageFormat::Jpeg;
  return makeError("image format: expected png or jpeg, got '" + text + "'");
}

std::string imageFormatName(ImageFormat format) { return format == ImageFormat::Png ? "png" : "jpeg"; }

Result<models::ChatImage> encodeChatImage(const cv::Mat& bgr, ImageFormat format, int jpegQuality) {
  const std::string name = format == ImageFormat::Png ? "PNG" : "JPEG";
  if (bgr.empty()) return makeError("there is no image to encode as " + name);
  std::vector<uchar> bytes;
  try {
    const bool ok = format == ImageFormat::Png
                        ? gw::image::imencode(".png", bgr, bytes)
                        : gw::image::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, std::clamp(jpegQuality, 1, 100)});
    if (!ok) return makeError("the image cannot be encoded as " + name);
  } catch (const cv::Exception& e) {
    return makeError("the image cannot be encoded as " + name + ": " + e.what());
  }
  models::ChatImage image;
  image.mimeType = format == ImageFormat::Png ? "image/png" : "image/jpeg";
  image.bytes.assign(bytes.begin(), bytes.end());
  return image;
}

Result<models::ChatImage> convertChatImage(const models::ChatImage& image, ImageFormat format) {
  if (image.mimeType == (format == ImageFormat::Png ? "image/png" : "image/jpeg")) return image;
  cv::Mat decoded;
  try {
    const std::vector<uchar> bytes(image.bytes.begin(), image.bytes.end());
    decoded = gw::image::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return makeError(std::string("the image cannot be decoded: ") + e.what());
  }
  if (decoded.empty()) return makeError("the image cannot be decoded (" + image.mimeType + ")");
  return encodeChatImage(decoded, format);
}

}  // namespace gw::document

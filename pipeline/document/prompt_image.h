// The image sent to the VLM, encoded as PNG (lossless, large) or JPEG (a tenth of the bytes, a
// faster request): the format is a setting, and each frame's image is encoded once.
#pragma once

#include "core/result.h"
#include "models/backend.h"

#include <opencv2/core.hpp>

#include <string>

namespace gw::document {

enum class ImageFormat { Png, Jpeg };

// "png" or "jpeg" ("jpg" too); anything else is refused with a message naming the choices.
Result<ImageFormat> parseImageFormat(const std::string& text);
std::string imageFormatName(ImageFormat format);  // "png" | "jpeg"

// Encodes a BGR image; JPEG at `jpegQuality` (1..100, the markers' thin lines stay legible at 90).
Result<models::ChatImage> encodeChatImage(const cv::Mat& bgr, ImageFormat format, int jpegQuality = 90);

// `image` in `format`: as it is when already so, else decoded and encoded once.
Result<models::ChatImage> convertChatImage(const models::ChatImage& image, ImageFormat format);

}  // namespace gw::document

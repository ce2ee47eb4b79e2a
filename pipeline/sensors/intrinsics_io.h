// Pinhole intrinsics from the forms users have them in: "fx,fy,cx,cy" text and Open3D's
// PinholeCameraIntrinsic JSON (width, height, column-major intrinsic_matrix).
#pragma once

#include "core/frame.h"
#include "core/result.h"

#include <string>

namespace gw {

// "fx,fy,cx,cy" (spaces allowed). Width and height stay 0: the loader takes them from the image.
Result<Intrinsics> parseIntrinsics(const std::string& text);

// {"width": W, "height": H, "intrinsic_matrix": [fx, 0, 0, 0, fy, 0, cx, cy, 1]}.
Result<Intrinsics> loadIntrinsicsJson(const std::string& path);

// Checks a K against the image size it is used with; fills width/height when they are 0.
Status fitIntrinsicsToImage(Intrinsics& K, int width, int height, const std::string& imagePath);

}  // namespace gw

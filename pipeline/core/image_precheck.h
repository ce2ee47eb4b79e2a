// Image bytes judged by their header before any decoder sees them. A decoder believes the frame
// size a header declares and allocates the whole frame before it decodes a pixel, so a file of a
// few hundred bytes can cost gigabytes; every image Groundwork reads (files, masks, compressed
// images in recordings and live topics) passes here first (image_codecs.cpp, sensors/image_decode).
//
// Read, with their headers checked: PNG, JPEG, TIFF (every directory), BMP, PNM (PBM, PGM, PPM),
// PAM and PFM. A frame over 8192 x 8192 pixels is refused, and so is one larger than the file's
// bytes could hold (uncompressed formats: the raster itself; compressed ones: a bound on their
// codec's ratio). Refused by their signature, as formats Groundwork has no use for: WebP,
// JPEG 2000, OpenEXR, Radiance HDR, Sun raster, DICOM, GIF and BigTIFF. Bytes of no known
// signature are left to the decoders, which decode nothing from them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace gw::image {

constexpr std::uint64_t kMaxDeclaredPixels = std::uint64_t(1) << 26;  // 8192 x 8192

// The formats read, for messages: "PNG, JPEG, TIFF, BMP, PNM (PBM, PGM, PPM), PAM and PFM".
extern const char* const kFormatsRead;

// Reads up to `n` bytes at `offset` into `out`; returns how many it read (0 past the end).
using ReadAt = std::function<std::size_t(std::uint64_t offset, unsigned char* out, std::size_t n)>;

// Why these bytes must not reach a decoder, or "" when they may. The reason reads after the
// file's name: "broken image: its TIFF header declares 40000 x 40000 pixels, more than 8192 x 8192",
// "a WebP image: not a format Groundwork reads (it reads PNG, JPEG, ...)".
std::string precheckImage(const ReadAt& read, std::uint64_t size);
std::string precheckImageBytes(const unsigned char* bytes, std::size_t size);
// A file that cannot be opened gives "" (the reader that opens it says why).
std::string precheckImageFile(const std::string& path);

}  // namespace gw::image

// PNG through libpng (see the header), with the transforms and settings OpenCV's own PNG codec
// asks libpng for, so that a file decodes to the same pixels and an image encodes to the same
// bytes either way. libpng reports errors with longjmp: every function below that calls setjmp
// holds only trivially destructible locals, and the images and row tables live in its caller.
#include "core/png_codec.h"

#include <opencv2/imgcodecs.hpp>  // the IMREAD_ and IMWRITE_ constants only (no imgcodecs symbol)

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdint>
#include <cstring>
#include <new>

namespace gw::image::png {
namespace {

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// cv::imread's limits (CV_IO_MAX_IMAGE_WIDTH, CV_IO_MAX_IMAGE_HEIGHT, CV_IO_MAX_IMAGE_PIXELS).
constexpr std::uint32_t kMaxSide = 1u << 20;
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 30;

// libpng's messages are not printed (a broken file is an empty image to the caller, as
// cv::imdecode gives it); an error ends the call through the jump buffer.
void onError(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void onWarning(png_structp, png_const_charp) {}

struct Input {
  const unsigned char* bytes;
  std::size_t size;
  std::size_t at;
};

void readInput(png_structp png, png_bytep out, png_size_t n) {
  auto* in = static_cast<Input*>(png_get_io_ptr(png));
  if (n > in->size - in->at) png_error(png, "truncated");
  std::memcpy(out, in->bytes + in->at, n);
  in->at += n;
}

void appendOutput(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<uchar>*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    out->insert(out->end(), data, data + n);
  } catch (const std::bad_alloc&) {
    ok = false;
  }
  if (!ok) png_error(png, "out of memory");
}

void flushOutput(png_structp) {}

// Whether the file has an eXIf chunk (cv::imread turns the image by its orientation: left to
// imgcodecs). Walks the chunk lengths only; a file cut short ends the walk.
bool hasExif(const unsigned char* bytes, std::size_t size) {
  for (std::size_t at = sizeof kSignature; at + 8 <= size;) {
    const std::uint32_t length = (std::uint32_t(bytes[at]) << 24) | (std::uint32_t(bytes[at + 1]) << 16) |
                                 (std::uint32_t(bytes[at + 2]) << 8) | bytes[at + 3];
    if (std::memcmp(bytes + at + 4, "eXIf", 4) == 0) return true;
    if (std::memcmp(bytes + at + 4, "IEND", 4) == 0) return false;
    if (length > size - at - 8) return false;
    at += std::size_t(length) + 12;
  }
  return false;
}

struct Header {
  png_uint_32 width = 0, height = 0;
  int bitDepth = 0, colourType = 0;
  bool transparency = false;  // a tRNS chunk
};

bool readHeader(png_structp png, png_infop info, Input* in, Header* h) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, in, readInput);
  png_read_info(png, info);
  png_get_IHDR(png, info, &h->width, &h->height, &h->bitDepth, &h->colourType, nullptr, nullptr, nullptr);
  png_bytep trans = nullptr;
  int count = 0;
  png_color_16p values = nullptr;
  h->transparency = png_get_tRNS(png, info, &trans, &count, &values) != 0 && count > 0;
  return true;
}

// The rows, transformed as OpenCV's decoder transforms them into an image of `depth` and
// `channels`; false on a broken file.
bool readRows(png_structp png, png_infop info, png_infop end, const Header& h, int depth, int channels,
              png_bytepp rows, std::size_t rowBytes) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (depth == CV_8U && h.bitDepth == 16) png_set_strip_16(png);
  else png_set_swap(png);  // 16-bit samples are big-endian in the file, host order in the image
  if (channels < 4) png_set_strip_alpha(png);
  else png_set_tRNS_to_alpha(png);
  if (h.colourType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((h.colourType & PNG_COLOR_MASK_COLOR) == 0 && h.bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
  const bool colour = channels > 1;
  if ((h.colourType & PNG_COLOR_MASK_COLOR) && colour) png_set_bgr(png);
  else if (colour) png_set_gray_to_rgb(png);
  else png_set_rgb_to_gray(png, 1, 0.299, 0.587);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  // What libpng will write per row must be what the image holds (a file whose transforms end in
  // another layout, e.g. grey+alpha read as 3 channels, is never written past its row).
  if (png_get_rowbytes(png, info) != rowBytes) return false;
  png_read_image(png, rows);
  png_read_end(png, end);
  return true;
}

struct ReadStructs {
  png_structp png = nullptr;
  png_infop info = nullptr, end = nullptr;
  ReadStructs() {
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, onError, onWarning);
    if (png) info = png_create_info_struct(png);
    if (png) end = png_create_info_struct(png);
  }
  ~ReadStructs() { png_destroy_read_struct(&png, &info, &end); }
  ReadStructs(const ReadStructs&) = delete;
  ReadStructs& operator=(const ReadStructs&) = delete;
  bool ok() const { return png && info && end; }
};

struct Settings {
  int level = -1;                                // -1: OpenCV's default (Sub filter, zlib level 1)
  int strategy = cv::IMWRITE_PNG_STRATEGY_RLE;  // OpenCV's default strategy
};

bool writeRows(png_structp png, png_infop info, const cv::Mat& image, const Settings& s, png_bytepp rows,
               std::vector<uchar>* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, appendOutput, flushOutput);
  if (s.level >= 0) {
    png_set_compression_level(png, s.level);
  } else {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
  }
  png_set_compression_strategy(png, s.strategy);
  const int channels = image.channels();
  png_set_IHDR(png, info, png_uint_32(image.cols), png_uint_32(image.rows), image.depth() == CV_8U ? 8 : 16,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_bgr(png);
  png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

bool isPng(const unsigned char* bytes, std::size_t size) {
  return size >= sizeof kSignature && std::memcmp(bytes, kSignature, sizeof kSignature) == 0;
}

std::optional<cv::Mat> decode(const unsigned char* bytes, std::size_t size, int flags) {
  if (!isPng(bytes, size)) return std::nullopt;
  // cv::imread's flags this handles: unchanged, or any mix of colour, any-depth and any-colour.
  const int known = cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR;
  if (flags != cv::IMREAD_UNCHANGED && (flags < 0 || (flags & ~known) != 0)) return std::nullopt;
  if (hasExif(bytes, size)) return std::nullopt;

  ReadStructs r;
  if (!r.ok()) return cv::Mat();
  Input in{bytes, size, 0};
  Header h;
  if (!readHeader(r.png, r.info, &in, &h)) return cv::Mat();
  if (h.width == 0 || h.height == 0 || h.width > kMaxSide || h.height > kMaxSide ||
      std::uint64_t(h.width) * h.height > kMaxPixels)
    return cv::Mat();

  // The type OpenCV's decoder gives the file, then what cv::imread's flags make of it.
  int channels = 1;
  if (h.colourType == PNG_COLOR_TYPE_RGB || h.colourType == PNG_COLOR_TYPE_PALETTE) channels = h.transparency ? 4 : 3;
  else if (h.colourType == PNG_COLOR_TYPE_GRAY_ALPHA || h.colourType == PNG_COLOR_TYPE_RGB_ALPHA) channels = 4;
  int depth = h.bitDepth == 16 ? CV_16U : CV_8U;
  if (flags != cv::IMREAD_UNCHANGED) {
    if ((flags & cv::IMREAD_ANYDEPTH) == 0) depth = CV_8U;
    channels = (flags & cv::IMREAD_COLOR) != 0 || ((flags & cv::IMREAD_ANYCOLOR) != 0 && channels > 1) ? 3 : 1;
  }

  cv::Mat image;
  std::vector<png_bytep> rows;
  try {
    image.create(int(h.height), int(h.width), CV_MAKETYPE(depth, channels));
    rows.resize(h.height);
  } catch (const std::exception&) {
    return cv::Mat();
  }
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = image.ptr(int(y));
  if (!readRows(r.png, r.info, r.end, h, depth, channels, rows.data(), image.cols * image.elemSize()))
    return cv::Mat();
  return image;
}

std::optional<std::vector<uchar>> encode(const cv::Mat& image, const std::vector<int>& params) {
  if (params.size() % 2 != 0) return std::nullopt;
  Settings s;
  for (std::size_t i = 0; i < params.size(); i += 2) {
    if (params[i] == cv::IMWRITE_PNG_COMPRESSION) {
      s.level = std::clamp(params[i + 1], 0, Z_BEST_COMPRESSION);
      s.strategy = cv::IMWRITE_PNG_STRATEGY_DEFAULT;
    } else if (params[i] == cv::IMWRITE_PNG_STRATEGY) {
      s.strategy = std::clamp(params[i + 1], 0, int(Z_FIXED));
    } else {
      return std::nullopt;  // bilevel and the rest: imgcodecs
    }
  }
  if (image.empty() || image.dims != 2) return std::nullopt;
  const int depth = image.depth();
  const int channels = image.channels();
  if ((depth != CV_8U && depth != CV_16U) || (channels != 1 && channels != 3 && channels != 4)) return std::nullopt;

  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  std::vector<uchar> file;
  std::vector<png_bytep> rows;
  bool ok = png && info;
  if (ok) {
    try {
      rows.resize(std::size_t(image.rows));
      file.reserve(image.total() * image.elemSize() / 2 + 1024);
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (ok) {
    for (int y = 0; y < image.rows; ++y) rows[std::size_t(y)] = const_cast<png_bytep>(image.ptr(y));
    ok = writeRows(png, info, image, s, rows.data(), &file);
  }
  png_destroy_write_struct(&png, &info);
  if (!ok) return std::nullopt;
  return file;
}

}  // namespace gw::image::png

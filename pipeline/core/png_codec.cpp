// PNG over zlib (see the header): the file layout and filters of the PNG specification (ISO/IEC
// 15948), the parameters OpenCV's PNG encoder uses.
#include "core/png_codec.h"

#include <opencv2/imgcodecs.hpp>  // the IMREAD_ and IMWRITE_ constants only (no imgcodecs symbol)

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace gw::image::png {
namespace {

constexpr std::array<unsigned char, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
// cv::imread's own limit (CV_IO_MAX_IMAGE_PIXELS) on the pixels of one image.
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 30;

std::uint32_t readBe32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

void appendBe32(std::vector<uchar>& out, std::uint32_t v) {
  out.push_back(uchar(v >> 24));
  out.push_back(uchar(v >> 16));
  out.push_back(uchar(v >> 8));
  out.push_back(uchar(v));
}

void appendChunk(std::vector<uchar>& out, const char type[4], const uchar* data, std::size_t size) {
  appendBe32(out, std::uint32_t(size));
  const std::size_t typeAt = out.size();
  out.insert(out.end(), type, type + 4);
  if (size > 0) out.insert(out.end(), data, data + size);
  const uLong crc = crc32(0L, out.data() + typeAt, uInt(4 + size));
  appendBe32(out, std::uint32_t(crc));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Row `row` (PNG byte order) filtered with `type` against `prior` (the row above, zeros for the
// first) into out[0..n).
void filterRow(int type, const uchar* row, const uchar* prior, std::size_t n, std::size_t bpp, uchar* out) {
  for (std::size_t i = 0; i < n; ++i) {
    const int a = i >= bpp ? row[i - bpp] : 0;
    const int b = prior[i];
    const int c = i >= bpp ? prior[i - bpp] : 0;
    int predicted = 0;
    switch (type) {
      case 1: predicted = a; break;
      case 2: predicted = b; break;
      case 3: predicted = (a + b) / 2; break;
      case 4: predicted = paeth(a, b, c); break;
      default: break;
    }
    out[i] = uchar(row[i] - predicted);
  }
}

// Undoes the filter of one row in place; false for a filter type the specification has not.
bool unfilterRow(int type, uchar* row, const uchar* prior, std::size_t n, std::size_t bpp) {
  switch (type) {
    case 0: return true;
    case 1:
      for (std::size_t i = bpp; i < n; ++i) row[i] = uchar(row[i] + row[i - bpp]);
      return true;
    case 2:
      for (std::size_t i = 0; i < n; ++i) row[i] = uchar(row[i] + prior[i]);
      return true;
    case 3:
      for (std::size_t i = 0; i < n; ++i) row[i] = uchar(row[i] + ((i >= bpp ? row[i - bpp] : 0) + prior[i]) / 2);
      return true;
    case 4:
      for (std::size_t i = 0; i < n; ++i)
        row[i] = uchar(row[i] + paeth(i >= bpp ? row[i - bpp] : 0, prior[i], i >= bpp ? prior[i - bpp] : 0));
      return true;
    default: return false;
  }
}

// One image row in PNG byte order: RGB(A) for BGR(A), big-endian samples for 16 bits.
void toPngOrder(const cv::Mat& image, int y, uchar* out) {
  const int channels = image.channels();
  const int cols = image.cols;
  if (image.depth() == CV_8U) {
    const uchar* src = image.ptr<uchar>(y);
    if (channels == 1) {
      std::memcpy(out, src, std::size_t(cols));
      return;
    }
    for (int x = 0; x < cols; ++x, src += channels, out += channels) {
      out[0] = src[2];
      out[1] = src[1];
      out[2] = src[0];
      if (channels == 4) out[3] = src[3];
    }
    return;
  }
  const std::uint16_t* src = image.ptr<std::uint16_t>(y);
  static constexpr int kPngOrder[4] = {2, 1, 0, 3};  // R G B A from B G R A
  for (int x = 0; x < cols; ++x, src += channels) {
    for (int k = 0; k < channels; ++k) {
      const std::uint16_t v = src[channels == 1 ? 0 : kPngOrder[k]];
      *out++ = uchar(v >> 8);
      *out++ = uchar(v & 0xff);
    }
  }
}

bool inflateAll(const std::vector<uchar>& in, uchar* out, std::size_t outSize) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return false;
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = uInt(in.size());
  z.next_out = out;
  z.avail_out = uInt(outSize);
  int rc = Z_OK;
  while (z.avail_out > 0 && rc == Z_OK) rc = inflate(&z, Z_NO_FLUSH);
  inflateEnd(&z);
  return z.avail_out == 0 && (rc == Z_OK || rc == Z_STREAM_END);
}

}  // namespace

bool isPng(const unsigned char* bytes, std::size_t size) {
  return size >= kSignature.size() && std::memcmp(bytes, kSignature.data(), kSignature.size()) == 0;
}

std::optional<cv::Mat> decode(const unsigned char* bytes, std::size_t size, int flags) {
  if (!isPng(bytes, size)) return std::nullopt;
  std::size_t at = kSignature.size();
  std::uint32_t width = 0, height = 0;
  int bitDepth = 0, colourType = -1;
  bool sawHeader = false, sawEnd = false;
  std::vector<uchar> compressed;
  while (at + 12 <= size) {
    const std::uint32_t length = readBe32(bytes + at);
    if (length > size - at - 12) return cv::Mat();  // a chunk past the end: truncated
    const unsigned char* type = bytes + at + 4;
    const unsigned char* data = type + 4;
    const bool critical = (type[0] & 0x20) == 0;
    if (critical && crc32(crc32(0L, Z_NULL, 0), type, length + 4) != readBe32(data + length)) return cv::Mat();
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (!sawHeader) {
      if (name != "IHDR" || length != 13) return cv::Mat();
      width = readBe32(data);
      height = readBe32(data + 4);
      bitDepth = data[8];
      colourType = data[9];
      if (data[10] != 0 || data[11] != 0) return cv::Mat();  // compression and filter methods are 0
      if (data[12] != 0) return std::nullopt;                 // interlaced
      if (bitDepth != 8 && bitDepth != 16) return std::nullopt;
      if (colourType != 0 && colourType != 2 && colourType != 6) return std::nullopt;  // palette, grey+alpha
      sawHeader = true;
    } else if (name == "IDAT") {
      compressed.insert(compressed.end(), data, data + length);
    } else if (name == "IEND") {
      sawEnd = true;
      break;
    } else if (name == "tRNS" || name == "eXIf" || name == "PLTE") {
      return std::nullopt;  // transparency becomes alpha, EXIF turns the image, a palette: imgcodecs
    } else if (critical) {
      return cv::Mat();  // an unknown critical chunk: libpng refuses the file
    }
    at += 12 + std::size_t(length);
  }
  if (!sawHeader || !sawEnd || compressed.empty()) return cv::Mat();
  if (width == 0 || height == 0 || std::uint64_t(width) * height > kMaxPixels) return cv::Mat();

  const int stored = colourType == 0 ? 1 : colourType == 2 ? 3 : 4;
  // What cv::imread makes of this file with these flags; the rest goes to imgcodecs.
  int outChannels = 0;
  if (flags == cv::IMREAD_UNCHANGED) outChannels = stored;
  else if (flags == cv::IMREAD_COLOR && bitDepth == 8) outChannels = 3;
  else if ((flags == cv::IMREAD_GRAYSCALE && bitDepth == 8) || flags == cv::IMREAD_ANYDEPTH ||
           flags == (cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR))
    outChannels = stored == 1 ? 1 : flags == (cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR) && stored == 3 ? 3 : 0;
  if (outChannels == 0) return std::nullopt;

  const std::size_t sampleBytes = std::size_t(bitDepth / 8);
  const std::size_t bpp = std::size_t(stored) * sampleBytes;
  const std::size_t rowBytes = std::size_t(width) * bpp;
  if ((rowBytes + 1) * height > 0xffffffffu) return cv::Mat();  // more than zlib's one-call limit
  std::vector<uchar> raw((rowBytes + 1) * height);
  if (!inflateAll(compressed, raw.data(), raw.size())) return cv::Mat();
  std::vector<uchar> zeros(rowBytes, 0);
  cv::Mat out(int(height), int(width), CV_MAKETYPE(bitDepth == 8 ? CV_8U : CV_16U, outChannels));
  for (std::uint32_t y = 0; y < height; ++y) {
    uchar* row = raw.data() + y * (rowBytes + 1);
    const uchar* prior = y == 0 ? zeros.data() : raw.data() + (y - 1) * (rowBytes + 1) + 1;
    if (!unfilterRow(row[0], row + 1, prior, rowBytes, bpp)) return cv::Mat();
    const uchar* src = row + 1;
    if (bitDepth == 8) {
      uchar* dst = out.ptr<uchar>(int(y));
      for (std::uint32_t x = 0; x < width; ++x, src += stored, dst += outChannels) {
        if (stored == 1) {
          for (int k = 0; k < outChannels; ++k) dst[k] = src[0];
        } else {
          dst[0] = src[2];
          dst[1] = src[1];
          dst[2] = src[0];
          if (outChannels == 4) dst[3] = src[3];
        }
      }
    } else {
      std::uint16_t* dst = out.ptr<std::uint16_t>(int(y));
      auto sample = [&](int k) { return std::uint16_t((src[2 * k] << 8) | src[2 * k + 1]); };
      for (std::uint32_t x = 0; x < width; ++x, src += bpp, dst += outChannels) {
        if (stored == 1) {
          dst[0] = sample(0);
        } else {
          dst[0] = sample(2);
          dst[1] = sample(1);
          dst[2] = sample(0);
          if (outChannels == 4) dst[3] = sample(3);
        }
      }
    }
  }
  return out;
}

std::optional<std::vector<uchar>> encode(const cv::Mat& image, const std::vector<int>& params) {
  if (params.size() % 2 != 0) return std::nullopt;
  int level = -1;
  for (std::size_t i = 0; i < params.size(); i += 2) {
    if (params[i] != cv::IMWRITE_PNG_COMPRESSION) return std::nullopt;
    level = std::clamp(params[i + 1], 0, 9);
  }
  if (image.empty() || image.dims != 2) return std::nullopt;
  const int depth = image.depth();
  const int channels = image.channels();
  if ((depth != CV_8U && depth != CV_16U) || (channels != 1 && channels != 3 && channels != 4)) return std::nullopt;

  const std::size_t sampleBytes = depth == CV_8U ? 1 : 2;
  const std::size_t bpp = std::size_t(channels) * sampleBytes;
  const std::size_t rowBytes = std::size_t(image.cols) * bpp;
  if ((rowBytes + 1) * std::size_t(image.rows) > 0xffffffffu) return std::nullopt;
  std::vector<uchar> filtered((rowBytes + 1) * std::size_t(image.rows));
  std::vector<uchar> current(rowBytes), prior(rowBytes, 0), trial(rowBytes);
  for (int y = 0; y < image.rows; ++y) {
    toPngOrder(image, y, current.data());
    uchar* out = filtered.data() + std::size_t(y) * (rowBytes + 1);
    int type = 1;  // OpenCV's default: the Sub filter on every row
    if (level >= 0) {  // libpng's heuristic: the filter whose bytes, signed, sum to the least
      std::uint64_t best = ~std::uint64_t(0);
      for (int t = 0; t <= 4; ++t) {
        filterRow(t, current.data(), prior.data(), rowBytes, bpp, trial.data());
        std::uint64_t sum = 0;
        for (const uchar v : trial) sum += std::uint64_t(std::abs(int(static_cast<signed char>(v))));
        if (sum < best) {
          best = sum;
          type = t;
        }
      }
    }
    out[0] = uchar(type);
    filterRow(type, current.data(), prior.data(), rowBytes, bpp, out + 1);
    std::swap(current, prior);
  }

  z_stream z{};
  if (deflateInit2(&z, level >= 0 ? level : Z_BEST_SPEED, Z_DEFLATED, 15, 9,
                   level >= 0 ? Z_DEFAULT_STRATEGY : Z_RLE) != Z_OK)
    return std::nullopt;
  std::vector<uchar> idat(deflateBound(&z, uLong(filtered.size())));
  z.next_in = filtered.data();
  z.avail_in = uInt(filtered.size());
  z.next_out = idat.data();
  z.avail_out = uInt(idat.size());
  const int rc = deflate(&z, Z_FINISH);
  const std::size_t idatSize = idat.size() - z.avail_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) return std::nullopt;

  std::vector<uchar> file(kSignature.begin(), kSignature.end());
  file.reserve(file.size() + idatSize + 64);
  uchar header[13];
  const auto be32 = [](uchar* p, std::uint32_t v) {
    p[0] = uchar(v >> 24);
    p[1] = uchar(v >> 16);
    p[2] = uchar(v >> 8);
    p[3] = uchar(v);
  };
  be32(header, std::uint32_t(image.cols));
  be32(header + 4, std::uint32_t(image.rows));
  header[8] = uchar(sampleBytes * 8);
  header[9] = uchar(channels == 1 ? 0 : channels == 3 ? 2 : 6);
  header[10] = header[11] = header[12] = 0;
  appendChunk(file, "IHDR", header, sizeof header);
  appendChunk(file, "IDAT", idat.data(), idatSize);
  appendChunk(file, "IEND", nullptr, 0);
  return file;
}

}  // namespace gw::image::png

// Image headers checked before decoding (see the header).
#include "core/image_precheck.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <vector>

namespace gw::image {

const char* const kFormatsRead = "PNG, JPEG, TIFF, BMP, PNM (PBM, PGM, PPM), PAM and PFM";

namespace {

// Decoded bytes per file byte that a compressed raster can reach: deflate tops out at 1032:1, LZW's
// 12-bit codes at about 3640:1, PackBits at 64:1; a baseline JPEG needs about one bit per 8 x 8
// block and component (kJpegPixelsPerByte keeps 4x of margin over 512 pixels a byte).
constexpr std::uint64_t kLosslessRatio = 4096;
constexpr std::uint64_t kJpegPixelsPerByte = 2048;
constexpr std::uint64_t kRlePixelsPerByte = 256;  // a BMP run is 2 bytes for up to 255 pixels
constexpr int kMaxTiffDirectories = 1024;
constexpr std::uint64_t kMaxTiffEntries = 1 << 20;  // in all directories together
constexpr std::size_t kMaxPnmHeader = 4096;

// The bytes through a window of 64 KiB, so that walking a header's small fields (a TIFF's directory
// entries, say) costs one read a window rather than one a field.
class Bytes {
 public:
  Bytes(const ReadAt& read, std::uint64_t size) : read_(read), size_(size) {}
  std::uint64_t size() const { return size_; }
  bool get(std::uint64_t offset, unsigned char* out, std::size_t n) const {
    if (offset > size_ || n > size_ - offset) return false;
    if (n > kWindow / 2) return read_(offset, out, n) == n;
    if (offset < windowAt_ || offset + n > windowAt_ + window_.size()) {
      window_.resize(std::size_t(std::min<std::uint64_t>(kWindow, size_ - offset)));
      if (read_(offset, window_.data(), window_.size()) != window_.size()) {
        window_.clear();
        return false;
      }
      windowAt_ = offset;
    }
    std::memcpy(out, window_.data() + (offset - windowAt_), n);
    return true;
  }
  std::optional<std::uint32_t> u16(std::uint64_t offset, bool littleEndian) const {
    unsigned char b[2];
    if (!get(offset, b, 2)) return std::nullopt;
    return littleEndian ? std::uint32_t(b[0] | (b[1] << 8)) : std::uint32_t((b[0] << 8) | b[1]);
  }
  std::optional<std::uint32_t> u32(std::uint64_t offset, bool littleEndian) const {
    unsigned char b[4];
    if (!get(offset, b, 4)) return std::nullopt;
    if (littleEndian) return std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) | (std::uint32_t(b[3]) << 24);
    return (std::uint32_t(b[0]) << 24) | (std::uint32_t(b[1]) << 16) | (std::uint32_t(b[2]) << 8) | std::uint32_t(b[3]);
  }

 private:
  static constexpr std::size_t kWindow = 64 * 1024;
  const ReadAt& read_;
  std::uint64_t size_;
  mutable std::vector<unsigned char> window_;
  mutable std::uint64_t windowAt_ = 0;
};

std::string broken(const char* format, const std::string& what) {
  return std::string("broken image: its ") + format + " header " + what;
}

std::string frameText(std::uint64_t w, std::uint64_t h) { return std::to_string(w) + " x " + std::to_string(h) + " pixels"; }

// The declared frame against the limits: `decoded` is what the decoder would produce from it (in
// bytes, or pixels where the bound is in pixels), `holdable` the most the file's bytes can give.
std::string checkFrame(const char* format, std::uint64_t w, std::uint64_t h, std::uint64_t decoded, std::uint64_t holdable,
                       std::uint64_t fileBytes) {
  if (w == 0 || h == 0) return broken(format, "declares a frame of " + frameText(w, h));
  if (w * h > kMaxDeclaredPixels) return broken(format, "declares " + frameText(w, h) + ", more than 8192 x 8192");
  if (decoded > holdable)
    return broken(format, "declares " + frameText(w, h) + ", more than its " + std::to_string(fileBytes) +
                              " bytes could hold");
  return {};
}

// Saturating products of declared sizes (a header's numbers may be anything).
std::uint64_t mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > UINT64_MAX / a) return UINT64_MAX;
  return a * b;
}

std::string checkPng(const Bytes& in) {
  unsigned char b[29];
  if (!in.get(0, b, sizeof b) || std::memcmp(b + 12, "IHDR", 4) != 0) return {};  // the decoder refuses it
  const std::uint64_t w = *in.u32(16, false), h = *in.u32(20, false);
  const unsigned depth = b[24], colour = b[25];
  const unsigned channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
  // The inflated stream: a filter byte and the packed samples of each row (interlacing adds less than 2x).
  const std::uint64_t rowBytes = (mul(mul(w, channels), depth) + 7) / 8 + 1;
  return checkFrame("PNG", w, h, mul(rowBytes, h), mul(in.size(), kLosslessRatio / 2), in.size());
}

// The frame header (SOF) of a JPEG, found by walking its segments; none before the scan data
// leaves the file to the decoder (which then decodes nothing).
std::string checkJpeg(const Bytes& in) {
  std::uint64_t i = 2;
  for (int steps = 0; steps < 1 << 20; ++steps) {
    unsigned char m[4];
    if (!in.get(i, m, 4)) return {};
    if (m[0] != 0xFF) {  // bytes between segments: libjpeg skips them to the next marker, so do we
      ++i;
      continue;
    }
    if (m[1] == 0xFF) {  // a fill byte
      ++i;
      continue;
    }
    if (m[1] == 0x00) {  // FF 00 is no marker: libjpeg discards the pair and looks on
      i += 2;
      continue;
    }
    if (m[1] == 0x01 || (m[1] >= 0xD0 && m[1] <= 0xD8)) {  // markers without a length
      i += 2;
      continue;
    }
    const bool frame = m[1] >= 0xC0 && m[1] <= 0xCF && m[1] != 0xC4 && m[1] != 0xC8 && m[1] != 0xCC;
    if (frame) {
      const auto h = in.u16(i + 5, false), w = in.u16(i + 7, false);
      if (!h || !w) return {};
      // height 0 means "given by a DNL marker later", which libjpeg does not support either
      return checkFrame("JPEG", *w, *h, mul(*w, *h), mul(in.size(), kJpegPixelsPerByte), in.size());
    }
    if (m[1] == 0xDA || m[1] == 0xD9) return {};  // the scan data, or the end, before any frame header
    i += 2 + ((std::uint64_t(m[2]) << 8) | m[3]);
  }
  return broken("JPEG", "is not followed by its frame header within a million segments");
}

// A TIFF directory entry's value `index` (SHORT or LONG), inline or at its offset.
std::optional<std::uint64_t> tiffValue(const Bytes& in, bool le, std::uint64_t entry, std::uint32_t index) {
  const auto type = in.u16(entry + 2, le), count = in.u32(entry + 4, le);
  if (!type || !count || index >= *count) return std::nullopt;
  const unsigned size = *type == 3 ? 2 : *type == 4 ? 4 : 0;
  if (size == 0) return std::nullopt;
  std::uint64_t at = entry + 8;
  if (std::uint64_t(*count) * size > 4) {
    const auto offset = in.u32(entry + 8, le);
    if (!offset) return std::nullopt;
    at = *offset;
  }
  at += std::uint64_t(index) * size;
  if (size == 2) {
    auto v = in.u16(at, le);
    return v ? std::optional<std::uint64_t>(*v) : std::nullopt;
  }
  auto v = in.u32(at, le);
  return v ? std::optional<std::uint64_t>(*v) : std::nullopt;
}

struct TiffDirectory {
  std::optional<std::uint64_t> width, height, tileWidth, tileHeight;
  std::uint64_t samples = 1, compression = 1, maxBits = 1;
  bool badBits = false;
};

std::string checkTiffDirectory(const Bytes& in, int index, const TiffDirectory& d) {
  const std::string which = "directory " + std::to_string(index + 1);
  if (!d.width || !d.height) return broken("TIFF", "(" + which + ") gives no width or height");
  if (d.badBits) return broken("TIFF", "(" + which + ") declares samples of 0 or more than 64 bits");
  if (d.samples == 0 || d.samples > 16)
    return broken("TIFF", "(" + which + ") declares " + std::to_string(d.samples) + " samples per pixel");
  std::uint64_t ratio = 0;
  switch (d.compression) {
    case 1: ratio = 1; break;  // none: the raster is in the file
    case 5: case 7: case 8: case 32946: case 32773: ratio = kLosslessRatio; break;  // LZW, JPEG, Deflate, PackBits
    default:
      return "a TIFF image with compression " + std::to_string(d.compression) +
             ": not read (TIFF is read uncompressed or with LZW, Deflate, PackBits or JPEG)";
  }
  const std::uint64_t bitsPerPixel = mul(d.samples, d.maxBits);  // bits
  const std::uint64_t decoded = mul(mul(*d.width, *d.height), bitsPerPixel) / 8;
  const std::uint64_t holdable = mul(in.size(), ratio);
  if (auto why = checkFrame("TIFF", *d.width, *d.height, decoded, holdable, in.size()); !why.empty())
    return why + " (" + which + ")";
  if (d.tileWidth || d.tileHeight) {
    const std::uint64_t tw = d.tileWidth.value_or(0), th = d.tileHeight.value_or(0);
    if (tw == 0 || th == 0 || tw > 8192 || th > 8192)
      return broken("TIFF", "(" + which + ") declares tiles of " + frameText(tw, th) + " (each side 1 to 8192)");
    if (mul(mul(tw, th), bitsPerPixel) / 8 > holdable)
      return broken("TIFF", "(" + which + ") declares tiles of " + frameText(tw, th) + ", more than its " +
                                std::to_string(in.size()) + " bytes could hold");
  }
  return {};
}

std::string checkTiff(const Bytes& in, bool le) {
  auto offset = in.u32(4, le);
  std::set<std::uint64_t> seen;
  std::uint64_t entries = 0;
  for (int index = 0; offset && *offset != 0; ++index) {
    if (index >= kMaxTiffDirectories)
      return broken("TIFF", "chains more than " + std::to_string(kMaxTiffDirectories) + " directories");
    if (!seen.insert(*offset).second) return broken("TIFF", "chains its directories in a loop");
    const auto count = in.u16(*offset, le);
    if (!count || *offset + 2 + std::uint64_t(*count) * 12 + 4 > in.size())
      return broken("TIFF", "(directory " + std::to_string(index + 1) + ") runs past the end of the file");
    entries += *count;
    if (entries > kMaxTiffEntries)
      return broken("TIFF", "has more than " + std::to_string(kMaxTiffEntries) + " directory entries");
    TiffDirectory d;
    for (std::uint32_t e = 0; e < *count; ++e) {
      const std::uint64_t entry = *offset + 2 + std::uint64_t(e) * 12;
      const auto tag = *in.u16(entry, le);
      const auto value = [&](std::uint32_t i) { return tiffValue(in, le, entry, i); };
      switch (tag) {
        case 256: d.width = value(0); break;
        case 257: d.height = value(0); break;
        case 259: d.compression = value(0).value_or(0); break;
        case 277: d.samples = value(0).value_or(0); break;
        case 322: d.tileWidth = value(0).value_or(0); break;
        case 323: d.tileHeight = value(0).value_or(0); break;
        case 258: {
          const std::uint32_t n = std::min<std::uint32_t>(in.u32(entry + 4, le).value_or(0), 16);
          d.maxBits = 0;
          for (std::uint32_t i = 0; i < n; ++i) {
            const auto bits = value(i);
            if (!bits || *bits == 0 || *bits > 64) d.badBits = true;
            else d.maxBits = std::max(d.maxBits, *bits);
          }
          if (n == 0) d.badBits = true;
          break;
        }
        default: break;
      }
    }
    if (auto why = checkTiffDirectory(in, index, d); !why.empty()) return why;
    offset = in.u32(*offset + 2 + std::uint64_t(*count) * 12, le);
  }
  if (seen.empty()) return broken("TIFF", "points to no image directory");
  return {};
}

std::string checkBmp(const Bytes& in) {
  const auto headerSize = in.u32(14, true);
  if (!headerSize) return {};
  std::int64_t w = 0, h = 0;
  std::uint32_t bits = 0, compression = 0;
  if (*headerSize == 12) {  // OS/2 BITMAPCOREHEADER
    w = in.u16(18, true).value_or(0), h = in.u16(20, true).value_or(0), bits = in.u16(24, true).value_or(0);
  } else if (*headerSize >= 40 && *headerSize <= 1024) {
    w = std::int32_t(in.u32(18, true).value_or(0)), h = std::int32_t(in.u32(22, true).value_or(0));
    bits = in.u16(28, true).value_or(0), compression = in.u32(30, true).value_or(0);
  } else {
    return broken("BMP", "has an information header of " + std::to_string(*headerSize) + " bytes");
  }
  if (w <= 0 || h == 0) return broken("BMP", "declares a frame of " + std::to_string(w) + " x " + std::to_string(h) + " pixels");
  const std::uint64_t width = std::uint64_t(w), height = std::uint64_t(h < 0 ? -h : h);
  if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32)
    return broken("BMP", "declares " + std::to_string(bits) + " bits per pixel");
  if (compression == 1 || compression == 2)  // RLE8, RLE4
    return checkFrame("BMP", width, height, mul(width, height), mul(in.size(), kRlePixelsPerByte), in.size());
  if (compression != 0 && compression != 3)
    return "a BMP image with compression " + std::to_string(compression) +
           ": not read (BMP is read uncompressed, with bit fields, or RLE)";
  const std::uint64_t rowBytes = (mul(width, bits) + 31) / 32 * 4;
  return checkFrame("BMP", width, height, mul(rowBytes, height), in.size(), in.size());
}

// PNM (P1-P6), PAM (P7) and PFM (PF, Pf): a text header of numbers, then the raster.
std::string checkNetpbm(const Bytes& in) {
  std::vector<unsigned char> head(std::size_t(std::min<std::uint64_t>(in.size(), kMaxPnmHeader)));
  if (!in.get(0, head.data(), head.size())) return {};
  const char kind = char(head[1]);
  const char* format = kind == '7' ? "PAM" : (kind == 'F' || kind == 'f') ? "PFM" : "PNM";
  std::size_t i = 2;
  const auto skipSpace = [&] {
    while (i < head.size()) {
      if (head[i] == '#')
        while (i < head.size() && head[i] != '\n') ++i;
      else if (std::isspace(head[i])) ++i;
      else break;
    }
  };
  const auto token = [&]() -> std::optional<std::string> {
    skipSpace();
    std::string t;
    while (i < head.size() && !std::isspace(head[i]) && head[i] != '#' && t.size() < 64) t += char(head[i++]);
    if (t.empty() || i >= head.size()) return std::nullopt;  // a header must end before its raster
    return t;
  };
  const auto number = [](const std::string& t) -> std::optional<std::uint64_t> {
    if (t.empty() || t.size() > 12 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return std::nullopt;
    return std::stoull(t);
  };
  const std::string incomplete = "is not complete (or not numbers) within its first " + std::to_string(kMaxPnmHeader) + " bytes";
  std::uint64_t w = 0, h = 0, channels = 1, maxval = 1;
  if (kind == '7') {
    bool end = false;
    for (int lines = 0; lines < 64 && !end; ++lines) {
      auto key = token();
      if (!key) return broken(format, incomplete);
      if (*key == "ENDHDR") {
        end = true;
        break;
      }
      auto value = token();
      if (!value) return broken(format, incomplete);
      if (*key == "TUPLTYPE") continue;
      auto n = number(*value);
      if (!n) return broken(format, "gives " + *key + " as '" + *value + "'");
      if (*key == "WIDTH") w = *n;
      else if (*key == "HEIGHT") h = *n;
      else if (*key == "DEPTH") channels = *n;
      else if (*key == "MAXVAL") maxval = *n;
    }
    if (!end) return broken(format, incomplete);
    if (channels == 0 || channels > 4) return broken(format, "declares DEPTH " + std::to_string(channels));
  } else {
    auto tw = token(), th = token();
    const auto nw = tw ? number(*tw) : std::nullopt, nh = th ? number(*th) : std::nullopt;
    if (!nw || !nh) return broken(format, incomplete);
    w = *nw, h = *nh;
    if (kind == 'F' || kind == 'f') {
      if (!token()) return broken(format, incomplete);  // the scale and byte order, a real number
      channels = kind == 'F' ? 3 : 1;
    } else if (kind != '1' && kind != '4') {
      auto tm = token();
      const auto nm = tm ? number(*tm) : std::nullopt;
      if (!nm) return broken(format, incomplete);
      maxval = *nm;
      channels = (kind == '3' || kind == '6') ? 3 : 1;
    }
  }
  if (kind != '1' && kind != '4' && kind != 'F' && kind != 'f' && (maxval == 0 || maxval > 65535))
    return broken(format, "declares a maximum sample value of " + std::to_string(maxval));
  const std::uint64_t raster = in.size() - std::min<std::uint64_t>(in.size(), i + 1);
  const std::uint64_t sampleBytes = maxval > 255 ? 2 : 1;
  std::uint64_t needed = 0;
  switch (kind) {
    case '1': case '2': case '3': needed = mul(mul(w, h), channels); break;  // text: a character a sample at least
    case '4': needed = mul((w + 7) / 8, h); break;
    case 'F': case 'f': needed = mul(mul(mul(w, h), channels), 4); break;
    default: needed = mul(mul(mul(w, h), channels), sampleBytes); break;
  }
  return checkFrame(format, w, h, needed, raster, in.size());
}

bool startsWith(const unsigned char* b, std::size_t n, const char* sig, std::size_t length) {
  return n >= length && std::memcmp(b, sig, length) == 0;
}

// Formats imgcodecs (OpenCV 4.6 as Debian builds it) would decode that Groundwork does not read.
const char* unreadFormat(const unsigned char* b, std::size_t n) {
  if (startsWith(b, n, "RIFF", 4) && n >= 12 && std::memcmp(b + 8, "WEBP", 4) == 0) return "a WebP image";
  if (startsWith(b, n, "\x00\x00\x00\x0cjP  \r\n\x87\n", 12) || startsWith(b, n, "\xff\x4f\xff\x51", 4))
    return "a JPEG 2000 image";
  if (startsWith(b, n, "\x76\x2f\x31\x01", 4)) return "an OpenEXR image";
  if (startsWith(b, n, "#?RADIANCE", 10) || startsWith(b, n, "#?RGBE", 6)) return "a Radiance HDR image";
  if (startsWith(b, n, "\x59\xa6\x6a\x95", 4)) return "a Sun raster image";
  if (startsWith(b, n, "GIF87a", 6) || startsWith(b, n, "GIF89a", 6)) return "a GIF image";
  if (startsWith(b, n, "II+\0", 4) || startsWith(b, n, "MM\0+", 4)) return "a BigTIFF image";
  if (n >= 132 && std::memcmp(b + 128, "DICM", 4) == 0) return "a DICOM image";
  // imgcodecs hands these two signatures to GDAL (its NITF and DTED drivers), a decoder of its own
  // far beyond the formats Groundwork reads.
  if (startsWith(b, n, "NITF", 4) || startsWith(b, n, "NSIF", 4)) return "a NITF image";
  if (n >= 144 && std::memcmp(b + 140, "DTED", 4) == 0) return "a DTED elevation file";
  return nullptr;
}

}  // namespace

std::string precheckImage(const ReadAt& read, std::uint64_t size) {
  unsigned char b[144] = {};
  const std::size_t n = read(0, b, std::size_t(std::min<std::uint64_t>(size, sizeof b)));
  const Bytes in(read, size);
  if (startsWith(b, n, "\x89PNG\r\n\x1a\n", 8)) return checkPng(in);
  // Each check below claims exactly the files imgcodecs gives that format's decoder (it tries its
  // decoders in turn, the first whose signature matches decodes): a file the check claimed but
  // imgcodecs did not would go on to the decoders after them, GDCM's DICOM reader among them (a
  // JPEG's FF D8 without its third byte FF and DICM at byte 128 aborted the process in GDCM).
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return checkJpeg(in);
  if (startsWith(b, n, "II*\0", 4)) return checkTiff(in, true);
  if (startsWith(b, n, "MM\0*", 4)) return checkTiff(in, false);
  if (startsWith(b, n, "BM", 2)) return checkBmp(in);
  if (n >= 3 && b[0] == 'P' && std::isspace(b[2]) &&
      ((b[1] >= '1' && b[1] <= '7') || b[1] == 'F' || b[1] == 'f'))
    return checkNetpbm(in);
  if (const char* what = unreadFormat(b, n))
    return std::string(what) + ": not a format Groundwork reads (it reads " + kFormatsRead + ")";
  return {};
}

std::string precheckImageBytes(const unsigned char* bytes, std::size_t size) {
  const ReadAt read = [bytes, size](std::uint64_t offset, unsigned char* out, std::size_t n) -> std::size_t {
    if (offset >= size) return 0;
    const std::size_t k = std::min<std::size_t>(n, size - std::size_t(offset));
    std::memcpy(out, bytes + offset, k);
    return k;
  };
  return precheckImage(read, size);
}

std::string precheckImageFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return {};
  file.seekg(0, std::ios::end);
  const std::streamoff end = file.tellg();
  if (end <= 0) return {};
  const ReadAt read = [&file](std::uint64_t offset, unsigned char* out, std::size_t n) -> std::size_t {
    file.clear();
    file.seekg(std::streamoff(offset));
    file.read(reinterpret_cast<char*>(out), std::streamsize(n));
    return std::size_t(file.gcount());
  };
  return precheckImage(read, std::uint64_t(end));
}

}  // namespace gw::image

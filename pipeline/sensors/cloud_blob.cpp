#include "sensors/cloud_blob.h"

#include "core/files.h"
#include "core/numbers.h"

#include <algorithm>
#include <charconv>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>
#include <sstream>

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

namespace {

// The lines of a header as std::getline reads them, with at most kMaxHeaderLine bytes of each kept
// and the rest skipped: a header line is short, and a file of one 1 GB line costs no 1 GB string.
constexpr std::size_t kMaxHeaderLine = 64 * 1024;

class HeaderLines {
 public:
  explicit HeaderLines(const std::string& path) : file_(std::fopen(path.c_str(), "rb")) {}
  ~HeaderLines() {
    if (file_) std::fclose(file_);
  }
  HeaderLines(const HeaderLines&) = delete;
  HeaderLines& operator=(const HeaderLines&) = delete;
  bool opened() const { return file_ != nullptr; }
  // The next line without its '\n'; false at the end of the file. `longer`: bytes were skipped.
  bool next(std::string& line, bool& longer) {
    line.clear();
    longer = false;
    bool any = false;
    for (int c; (c = getc_unlocked(file_)) != EOF;) {
      ++offset_, any = true;
      if (c == '\n') return true;
      if (line.size() < kMaxHeaderLine) line.push_back(char(c));
      else longer = true;
    }
    return any;
  }
  // Bytes consumed so far: where the next line starts.
  std::uint64_t offset() const { return offset_; }

 private:
  std::FILE* file_;
  std::uint64_t offset_ = 0;
};

// a * b, or the largest uint64 when that overflows.
std::uint64_t saturatingProduct(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

// PCL's readHeader allocates the cloud its header declares (`POINTS n` resizes the data to n times
// the point size at once: a 300-byte file can ask for 4 GB), so the header is read first here as
// PCL reads it, and every size it declares is compared with what the file can hold before PCL is
// called. As in PCL: empty lines are skipped and count for nothing; a key is recognised by its
// first letters (WIDTHX is WIDTH, POINTSX is POINTS); '#' lines and VERSION are skipped; the
// header ends at the first line that is none of these, which PCL reads even after DATA. Headers
// PCL would misread (FIELDS, SIZE, TYPE or COUNT twice, field sizes other than 1, 2, 4 or 8,
// negative counts) are refused, so the sizes below are the ones PCL computes.
Status checkPcdDeclaredSize(const std::string& path, std::uint64_t maxBytes) {
  HeaderLines lines(path);
  if (!lines.opened()) return makeError(path + ": cannot open for reading");
  auto refuse = [&](const std::string& why) { return makeError(path + ": PCD header " + why + " (corrupt)"); };
  std::size_t fields = 0;
  bool sawFields = false, sawSize = false, sawType = false, sawCount = false, sawData = false;
  std::vector<std::int64_t> sizes;
  std::uint64_t pointStep = 0, allocated = 0;
  std::uint32_t width = 0, height = 0, points = 0;  // PCL's types, read as PCL reads them
  bool sawWidth = false, sawHeight = false;
  int dataType = 0;
  std::uint64_t dataIndex = 0;
  std::string line;
  bool longer = false;
  while (lines.next(line, longer)) {
    if (line.empty()) continue;
    std::istringstream words(line);
    words.imbue(std::locale::classic());
    std::string key;
    words >> key;
    if (!key.empty() && key[0] == '#') continue;
    // A key cut off by the line limit is still decided when its first 9 bytes (VIEWPOINT's length,
    // the longest key) are there.
    if (longer && (key.empty() || (words.eof() && key.size() < 9)))
      return refuse("has a line of more than " + std::to_string(kMaxHeaderLine) + " bytes");
    auto is = [&](const char* name) { return key.compare(0, std::strlen(name), name) == 0; };
    if (is("VERSION")) continue;
    const bool known = is("FIELDS") || is("COLUMNS") || is("SIZE") || is("TYPE") || is("COUNT") ||
                       is("WIDTH") || is("HEIGHT") || is("VIEWPOINT") || is("POINTS") || is("DATA");
    if (!known) break;  // PCL's header ends here
    if (longer) return refuse("line '" + key + "' is longer than " + std::to_string(kMaxHeaderLine) + " bytes");
    std::vector<std::string> tokens;  // PCL splits on tab, CR and space
    for (std::size_t at = line.find_first_not_of("\t\r "); at != std::string::npos;) {
      const std::size_t end = line.find_first_of("\t\r ", at);
      tokens.push_back(line.substr(at, end == std::string::npos ? std::string::npos : end - at));
      at = end == std::string::npos ? end : line.find_first_not_of("\t\r ", end);
    }
    const std::size_t values = tokens.empty() ? 0 : tokens.size() - 1;
    auto once = [](bool& seen) {
      const bool first = !seen;
      seen = true;
      return first;
    };
    if (is("FIELDS") || is("COLUMNS")) {
      if (!once(sawFields)) return refuse("gives FIELDS twice");
      fields = values;
      pointStep = 4 * fields;  // PCL's default: float32 fields
    } else if (is("SIZE")) {
      if (!once(sawSize)) return refuse("gives SIZE twice");
      if (!sawFields || values != fields) return refuse("has a SIZE line that does not match its FIELDS");
      pointStep = 0;
      for (std::size_t i = 0; i < fields; ++i) {
        int size = 0;
        words >> size;
        if (size != 1 && size != 2 && size != 4 && size != 8)
          return refuse("gives a field the size " + std::to_string(size) + " (1, 2, 4 or 8 bytes are read)");
        sizes.push_back(size);
        pointStep += std::uint64_t(size);
      }
    } else if (is("TYPE")) {
      if (!once(sawType)) return refuse("gives TYPE twice");
      if (!sawSize || values != fields) return refuse("has a TYPE line that does not match its FIELDS and SIZE");
    } else if (is("COUNT")) {
      if (!once(sawCount)) return refuse("gives COUNT twice");
      if (!sawType || values != fields) return refuse("has a COUNT line that does not match its FIELDS, SIZE and TYPE");
      pointStep = 0;
      for (std::size_t i = 0; i < fields; ++i) {
        int count = 0;
        words >> count;
        if (count < 0) return refuse("gives a field the count " + std::to_string(count));
        pointStep += std::uint64_t(count) * std::uint64_t(sizes[i]);
      }
      if (pointStep > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
        return refuse("declares points of " + std::to_string(pointStep) + " bytes each");
    } else if (is("WIDTH")) {
      if (!(words >> width)) return refuse("has a WIDTH that is not a number");
      sawWidth = true;
    } else if (is("HEIGHT")) {
      if (!(words >> height)) return refuse("has a HEIGHT that is not a number");
      sawHeight = true;
    } else if (is("POINTS")) {
      if (pointStep == 0) return refuse("gives POINTS before the fields");
      words >> points;
      allocated = std::max(allocated, saturatingProduct(points, pointStep));  // PCL resizes here
    } else if (is("DATA")) {
      if (values < 1) return refuse("has a DATA line without a format");
      dataType = tokens[1].compare(0, 17, "binary_compressed") == 0 ? 2 : tokens[1].compare(0, 6, "binary") == 0 ? 1 : 0;
      dataIndex = lines.offset();
      sawData = true;
    }
  }
  if (!sawData) return makeError(path + ": not a readable PCD file (its header has no DATA line)");
  const std::uint64_t cells = saturatingProduct(sawWidth || sawHeight ? width : points, sawHeight ? height : 1);
  const std::uint64_t declared = std::max(allocated, saturatingProduct(cells, pointStep));
  const std::uint64_t fileBytes = std::filesystem::file_size(path);
  const std::uint64_t body = fileBytes > dataIndex ? fileBytes - dataIndex : 0;
  // Binary data as it is; ASCII at two characters a value at least (a digit and a separator) for
  // at most 8 bytes; binary_compressed at LZF's best ratio, under 100:1.
  const std::uint64_t holds = dataType == 1 ? body : dataType == 2 ? saturatingProduct(body, 100) : saturatingProduct(body, 4);
  if (declared > maxBytes || declared > holds)
    return makeError(path + ": cannot read the point data (the header declares " + std::to_string(declared) +
                     " bytes of points, more than the " + std::to_string(body) + " bytes after it can hold" +
                     (declared > maxBytes ? " and more than this reader accepts" : "") + "): file truncated or corrupt");
  return {};
}

// binary_compressed data starts with two little-endian uint32: the compressed and the
// uncompressed size. PCL resizes the cloud to the second without checking it, so both are checked
// here: the compressed bytes must lie in the file, the uncompressed size must be what the header
// declares (PCL's writer always makes them equal).
Status checkCompressedSizes(const std::string& path, std::uint64_t dataIndex, std::uint64_t fileBytes,
                            std::uint64_t declaredBytes) {
  std::ifstream in(path, std::ios::binary);
  unsigned char sizes[8] = {};
  if (dataIndex + 8 > fileBytes || !in.seekg(std::streamoff(dataIndex)) ||
      !in.read(reinterpret_cast<char*>(sizes), 8))
    return makeError(path + ": binary_compressed data has no size record (file truncated)");
  auto u32 = [&](int at) {
    return std::uint64_t(sizes[at]) | std::uint64_t(sizes[at + 1]) << 8 |
           std::uint64_t(sizes[at + 2]) << 16 | std::uint64_t(sizes[at + 3]) << 24;
  };
  const std::uint64_t compressed = u32(0), uncompressed = u32(4);
  if (dataIndex + 8 + compressed > fileBytes)
    return makeError(path + ": binary_compressed data declares " + std::to_string(compressed) +
                     " compressed bytes, more than the file holds (truncated or corrupt)");
  if (uncompressed != declaredBytes)
    return makeError(path + ": binary_compressed data unpacks to " + std::to_string(uncompressed) +
                     " bytes, but the header declares " + std::to_string(declaredBytes) +
                     " (corrupt)");
  return {};
}

}  // namespace

namespace {

// The PCD header as PCL 1.13's PCDReader::readHeader reads it (the rules checkPcdDeclaredSize
// mirrors): fields default to one float32 each until SIZE, TYPE and COUNT say otherwise; a key is
// recognised by its first letters; the header ends at the first line that is no key. Groundwork
// reads PCD files itself (pcl_io would bring its VTK chain into every command, docs/install.md).
struct PcdLayout {
  pcl::PCLPointCloud2 header;  // fields, width, height, point_step, row_step; no data
  int dataType = 0;            // 0 ascii, 1 binary, 2 binary_compressed
  std::uint64_t dataIndex = 0;
  std::uint64_t points = 0;
};

std::uint8_t pcdFieldType(int size, char type) {
  using F = pcl::PCLPointField;
  if (type == 'I' && size == 1) return F::INT8;
  if (type == 'I' && size == 2) return F::INT16;
  if (type == 'I' && size == 4) return F::INT32;
  if (type == 'U' && size == 1) return F::UINT8;
  if (type == 'U' && size == 2) return F::UINT16;
  if (type == 'U' && size == 4) return F::UINT32;
  if (type == 'F' && size == 4) return F::FLOAT32;
  if (type == 'F' && size == 8) return F::FLOAT64;
  return 0;
}

std::vector<std::string> splitWords(const std::string& line, const char* separators) {
  std::vector<std::string> tokens;
  for (std::size_t at = line.find_first_not_of(separators); at != std::string::npos;) {
    const std::size_t end = line.find_first_of(separators, at);
    tokens.push_back(line.substr(at, end == std::string::npos ? std::string::npos : end - at));
    at = end == std::string::npos ? end : line.find_first_not_of(separators, end);
  }
  return tokens;
}

template <typename T>
bool wholeNumber(const std::string& text, T& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

Result<PcdLayout> parsePcdHeader(const std::string& path) {
  HeaderLines lines(path);
  if (!lines.opened()) return makeError(path + ": cannot open for reading");
  auto bad = [&](const std::string& why) {
    return makeError(path + ": not a readable PCD file (" + why + ")");
  };
  PcdLayout out;
  pcl::PCLPointCloud2& h = out.header;
  std::vector<int> sizes;
  bool sawWidth = false, sawHeight = false, sawData = false;
  std::string line;
  bool longer = false;
  while (lines.next(line, longer)) {
    if (line.empty()) continue;
    const std::vector<std::string> st = splitWords(line, "\t\r ");
    if (st.empty()) break;  // PCL's key is then empty: no key, the header ends
    const std::string& key = st[0];
    if (key[0] == '#') continue;
    auto is = [&](const char* name) { return key.compare(0, std::strlen(name), name) == 0; };
    const std::size_t values = st.size() - 1;
    if (is("VERSION")) continue;
    if (is("FIELDS") || is("COLUMNS")) {
      h.fields.assign(values, pcl::PCLPointField());
      for (std::size_t i = 0; i < values; ++i) {
        h.fields[i].name = st[i + 1];
        h.fields[i].offset = std::uint32_t(4 * i);
        h.fields[i].datatype = pcl::PCLPointField::FLOAT32;
        h.fields[i].count = 1;
      }
      sizes.assign(values, 4);
      h.point_step = std::uint32_t(4 * values);
    } else if (is("SIZE")) {
      if (values != h.fields.size()) return bad("SIZE does not match FIELDS");
      for (std::size_t i = 0; i < values; ++i)
        if (!wholeNumber(st[i + 1], sizes[i])) return bad("SIZE '" + st[i + 1] + "' is not a number");
    } else if (is("TYPE")) {
      if (values != h.fields.size()) return bad("TYPE does not match FIELDS");
      for (std::size_t i = 0; i < values; ++i) {
        h.fields[i].datatype = pcdFieldType(sizes[i], st[i + 1][0]);
        if (h.fields[i].datatype == 0)
          return bad("field '" + h.fields[i].name + "' has the unknown type " + st[i + 1] +
                     " of " + std::to_string(sizes[i]) + " bytes");
      }
    } else if (is("COUNT")) {
      if (values != h.fields.size()) return bad("COUNT does not match FIELDS");
      for (std::size_t i = 0; i < values; ++i) {
        int count = 0;
        if (!wholeNumber(st[i + 1], count) || count < 0) return bad("COUNT '" + st[i + 1] + "' is not a count");
        h.fields[i].count = std::uint32_t(count);
      }
    } else if (is("WIDTH")) {
      if (values < 1 || !wholeNumber(st[1], h.width)) return bad("WIDTH is not a number");
      sawWidth = true;
    } else if (is("HEIGHT")) {
      if (values < 1 || !wholeNumber(st[1], h.height)) return bad("HEIGHT is not a number");
      sawHeight = true;
    } else if (is("VIEWPOINT")) {
      continue;
    } else if (is("POINTS")) {
      std::uint32_t points = 0;
      if (values < 1 || !wholeNumber(st[1], points)) return bad("POINTS is not a number");
      out.points = points;
    } else if (is("DATA")) {
      if (values < 1) return bad("DATA names no format");
      out.dataType = st[1].compare(0, 17, "binary_compressed") == 0 ? 2 : st[1].compare(0, 6, "binary") == 0 ? 1 : 0;
      out.dataIndex = lines.offset();
      sawData = true;
    } else {
      break;
    }
  }
  if (!sawData || h.fields.empty()) return bad("bad or missing header");
  // Offsets and the point size from the final SIZE and COUNT lines.
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    h.fields[i].offset = std::uint32_t(offset);
    offset += std::uint64_t(h.fields[i].count) * std::uint64_t(sizes[i]);
  }
  if (offset > std::uint64_t(std::numeric_limits<std::int32_t>::max())) return bad("points too large");
  h.point_step = std::uint32_t(offset);
  if (!sawWidth && !sawHeight) h.width = std::uint32_t(out.points);
  if (!sawHeight) {
    h.height = 1;
    if (h.width == 0) h.width = std::uint32_t(out.points);
  } else if (h.width == 0 && out.points != 0) {
    return bad("HEIGHT given but no WIDTH");
  }
  if (std::uint64_t(h.width) * h.height != out.points)
    return bad("WIDTH x HEIGHT (" + std::to_string(h.width) + "x" + std::to_string(h.height) +
               ") is not POINTS (" + std::to_string(out.points) + ")");
  h.row_step = h.point_step * h.width;
  h.is_dense = true;
  return out;
}

// LZF (the PCD binary_compressed codec): literal runs and back references. Every length is checked
// against both buffers; a corrupt stream is an error, never a read or a write out of bounds.
bool lzfDecompress(const std::uint8_t* in, std::size_t inSize, std::uint8_t* out, std::size_t outSize) {
  std::size_t ip = 0, op = 0;
  while (ip < inSize) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // ctrl + 1 literal bytes
      const std::size_t n = ctrl + 1;
      if (ip + n > inSize || op + n > outSize) return false;
      std::memcpy(out + op, in + ip, n);
      ip += n, op += n;
      continue;
    }
    std::size_t n = ctrl >> 5;
    if (n == 7) {
      if (ip >= inSize) return false;
      n += in[ip++];
    }
    if (ip >= inSize) return false;
    const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    n += 2;
    if (back > op || op + n > outSize) return false;
    for (std::size_t i = 0; i < n; ++i, ++op) out[op] = out[op - back];  // may overlap
  }
  return op == outSize;
}

std::size_t fieldBytes(std::uint8_t type) {
  using F = pcl::PCLPointField;
  return type == F::INT8 || type == F::UINT8 ? 1 : type == F::INT16 || type == F::UINT16 ? 2
         : type == F::FLOAT64 ? 8 : 4;
}

// One ASCII value into its field's slot; NaN as PCL writes it ("nan"). False when not a number.
bool storeAscii(const std::string& text, std::uint8_t type, std::uint8_t* at) {
  using F = pcl::PCLPointField;
  if (type == F::FLOAT32 || type == F::FLOAT64) {
    double v = 0;
    if (text == "nan" || text == "NaN" || text == "-nan") v = std::numeric_limits<double>::quiet_NaN();
    else if (!wholeNumber(text, v)) return false;
    if (type == F::FLOAT32) {
      const float f = static_cast<float>(v);
      std::memcpy(at, &f, 4);
    } else {
      std::memcpy(at, &v, 8);
    }
    return true;
  }
  std::int64_t v = 0;
  if (!wholeNumber(text, v)) return false;
  switch (type) {
    case F::INT8: { const auto x = static_cast<std::int8_t>(v); std::memcpy(at, &x, 1); break; }
    case F::UINT8: { const auto x = static_cast<std::uint8_t>(v); std::memcpy(at, &x, 1); break; }
    case F::INT16: { const auto x = static_cast<std::int16_t>(v); std::memcpy(at, &x, 2); break; }
    case F::UINT16: { const auto x = static_cast<std::uint16_t>(v); std::memcpy(at, &x, 2); break; }
    case F::INT32: { const auto x = static_cast<std::int32_t>(v); std::memcpy(at, &x, 4); break; }
    default: { const auto x = static_cast<std::uint32_t>(v); std::memcpy(at, &x, 4); break; }
  }
  return true;
}

Status readPcdBody(const std::string& path, const PcdLayout& layout, pcl::PCLPointCloud2& blob) {
  const std::uint64_t bytes = layout.points * blob.point_step;
  blob.data.assign(bytes, 0);
  std::ifstream in(path, std::ios::binary);
  if (!in || !in.seekg(std::streamoff(layout.dataIndex)))
    return makeError(path + ": cannot read the point data (file truncated)");
  auto truncated = [&] {
    return makeError(path + ": cannot read the point data (header declares " + std::to_string(blob.width) +
                     "x" + std::to_string(blob.height) + " points): file truncated or corrupt");
  };
  if (layout.dataType == 1) {
    if (!in.read(reinterpret_cast<char*>(blob.data.data()), std::streamsize(bytes))) return truncated();
    return {};
  }
  if (layout.dataType == 2) {
    unsigned char sizes[8] = {};
    if (!in.read(reinterpret_cast<char*>(sizes), 8)) return truncated();
    auto u32 = [&](int at) {
      return std::uint32_t(sizes[at]) | std::uint32_t(sizes[at + 1]) << 8 |
             std::uint32_t(sizes[at + 2]) << 16 | std::uint32_t(sizes[at + 3]) << 24;
    };
    std::vector<std::uint8_t> packed(u32(0)), plain(u32(4));
    if (!in.read(reinterpret_cast<char*>(packed.data()), std::streamsize(packed.size()))) return truncated();
    if (!lzfDecompress(packed.data(), packed.size(), plain.data(), plain.size()))
      return makeError(path + ": binary_compressed data does not unpack (corrupt)");
    // Field by field (x x x ... y y y ...), PCL's '_' padding fields left out.
    std::uint64_t at = 0;
    for (const auto& f : blob.fields) {
      if (f.name == "_") continue;
      const std::uint64_t width = std::uint64_t(f.count) * fieldBytes(f.datatype);
      if (at + width * layout.points > plain.size()) return truncated();
      for (std::uint64_t i = 0; i < layout.points; ++i)
        std::memcpy(blob.data.data() + i * blob.point_step + f.offset, plain.data() + at + i * width, width);
      at += width * layout.points;
    }
    return {};
  }
  std::size_t valuesPerPoint = 0;
  for (const auto& f : blob.fields) valuesPerPoint += f.count;
  std::string line;
  std::uint64_t point = 0, lineNo = 0;
  while (point < layout.points && std::getline(in, line)) {
    ++lineNo;
    const std::vector<std::string> st = splitWords(line, "\t\r ");
    if (st.empty()) continue;
    if (st.size() != valuesPerPoint)
      return makeError(path + ": data line " + std::to_string(lineNo) + " has " + std::to_string(st.size()) +
                       " values, the header's fields " + std::to_string(valuesPerPoint) + " (corrupt)");
    std::size_t k = 0;
    std::uint8_t* p = blob.data.data() + point * blob.point_step;
    for (const auto& f : blob.fields)
      for (std::uint32_t c = 0; c < f.count; ++c, ++k)
        if (!storeAscii(st[k], f.datatype, p + f.offset + c * fieldBytes(f.datatype)))
          return makeError(path + ": data line " + std::to_string(lineNo) + ": '" + st[k] +
                           "' is not a number (field '" + f.name + "')");
    ++point;
  }
  if (point < layout.points) return truncated();
  return {};
}

}  // namespace

Result<pcl::PCLPointCloud2> readPcdHeader(const std::string& path, std::uint64_t maxBytes) {
  if (auto st = checkReadableFile(path, maxBytes); !st) return Error{st.error()};
  if (auto st = checkPcdDeclaredSize(path, maxBytes); !st) return Error{st.error()};
  auto layout = parsePcdHeader(path);
  if (!layout) return Error{layout.error()};
  const pcl::PCLPointCloud2& header = layout->header;
  const int dataType = layout->dataType;
  const std::uint64_t dataIndex = layout->dataIndex;
  const std::uint64_t points = std::uint64_t(header.width) * header.height;
  const std::uint64_t bytes = points * std::max<std::uint32_t>(header.point_step, 1);
  if (bytes > maxBytes)
    return makeError(path + ": header declares " + std::to_string(header.width) + "x" +
                     std::to_string(header.height) +
                     " points, more than this reader accepts (corrupt header?)");
  // The points must fit the file before they are allocated and parsed: binary data as it is,
  // ASCII at two characters a point at least, binary_compressed at LZF's best ratio (under 100:1).
  const std::uint64_t fileBytes = std::filesystem::file_size(path);
  const bool fits = dataType == 0   ? points * 2 <= fileBytes
                    : dataType == 1 ? bytes <= fileBytes - std::min<std::uint64_t>(dataIndex, fileBytes)
                                    : bytes <= fileBytes * 100;
  if (!fits)
    return makeError(path + ": cannot read the point data (header declares " +
                     std::to_string(header.width) + "x" + std::to_string(header.height) +
                     " points, more than the " + std::to_string(fileBytes) +
                     "-byte file holds): file truncated or corrupt");
  if (dataType == 2)
    if (auto st = checkCompressedSizes(path, dataIndex, fileBytes, bytes); !st) return Error{st.error()};
  return header;
}

Result<pcl::PCLPointCloud2> readPcdBlob(const std::string& path, std::uint64_t maxBytes) {
  auto header = readPcdHeader(path, maxBytes);
  if (!header) return header;
  if (std::uint64_t(header->width) * header->height == 0)
    return makeError(path + ": empty cloud (0 points)");
  auto layout = parsePcdHeader(path);
  if (!layout) return Error{layout.error()};
  pcl::PCLPointCloud2 blob = layout->header;
  try {
    if (auto st = readPcdBody(path, *layout, blob); !st) return Error{st.error()};
  } catch (const std::exception& e) {
    return makeError(path + ": cannot read the point data (" + e.what() + ")");
  }
  return blob;
}

namespace {

// PCL's PLY reader fails an assertion (and without it writes past its point buffer) on header
// layouts it does not expect: a list property in the vertex element, colour properties other
// than red, green, blue [, alpha] in that order, a property name given twice, obj_info lines.
// A scan needs only plain vertices, so the header is checked against those first.
Status refuseUnsafePlyHeader(const std::string& path) {
  HeaderLines lines(path);
  if (!lines.opened()) return makeError(path + ": cannot open for reading");
  std::string line;
  bool longer = false;
  bool inVertex = false;
  std::vector<std::string> vertexProperties;
  auto refuse = [&](const std::string& why) { return makeError(path + ": PLY header " + why + " (not supported)"); };
  auto listed = [](const std::vector<std::string>& names, const std::string& name) {
    for (const auto& n : names)
      if (n == name) return true;
    return false;
  };
  while (lines.next(line, longer)) {
    if (longer) return refuse("has a line of more than " + std::to_string(kMaxHeaderLine) + " bytes");
    std::istringstream words(line);
    std::string keyword, what, name;
    if (!(words >> keyword)) continue;
    if (keyword == "end_header") break;
    if (keyword == "obj_info") return refuse("has an obj_info line");
    words >> what;
    if (keyword == "element") inVertex = what == "vertex";
    if (keyword != "property" || !inVertex) continue;
    if (what == "list") return refuse("gives the vertices a list property");
    if (!(words >> name)) return refuse("has a property without a name");
    if (listed(vertexProperties, name))
      return refuse("names the vertex property '" + name + "' twice");
    vertexProperties.push_back(name);
  }
  // Colour, when present, is red, green, blue (diffuse_ or not) in a row, then optionally alpha.
  static const std::vector<std::string> colours = {"red", "green", "blue", "alpha", "diffuse_red",
                                                   "diffuse_green", "diffuse_blue", "diffuse_alpha"};
  for (std::size_t i = 0; i < vertexProperties.size(); ++i) {
    if (!listed(colours, vertexProperties[i])) continue;
    const std::string prefix = vertexProperties[i].rfind("diffuse_", 0) == 0 ? "diffuse_" : "";
    if (vertexProperties[i] != prefix + "red" || i + 2 >= vertexProperties.size() ||
        vertexProperties[i + 1] != prefix + "green" || vertexProperties[i + 2] != prefix + "blue")
      return refuse("has vertex colours other than red, green, blue in that order");
    i += 2;
    if (i + 1 < vertexProperties.size() && vertexProperties[i + 1] == prefix + "alpha") ++i;
  }
  return {};
}

}  // namespace

namespace {

// PLY, read by Groundwork itself: the vertex element's scalar properties become fields (red,
// green, blue [, alpha] one packed rgb / rgba field, 0x00RRGGBB as PCL packs it); every other
// element (faces, a camera) is read past. ascii, binary_little_endian and binary_big_endian.
struct PlyProperty {
  std::string name;
  std::string type, countType;  // countType set: a list property
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

std::uint8_t plyFieldType(const std::string& t) {
  using F = pcl::PCLPointField;
  if (t == "char" || t == "int8") return F::INT8;
  if (t == "uchar" || t == "uint8") return F::UINT8;
  if (t == "short" || t == "int16") return F::INT16;
  if (t == "ushort" || t == "uint16") return F::UINT16;
  if (t == "int" || t == "int32") return F::INT32;
  if (t == "uint" || t == "uint32") return F::UINT32;
  if (t == "float" || t == "float32") return F::FLOAT32;
  if (t == "double" || t == "float64") return F::FLOAT64;
  return 0;
}

// Reads the PLY body value by value: one token of an ASCII body or one binary number.
class PlyValues {
 public:
  PlyValues(std::istream& in, int format) : in_(in), format_(format) {}
  // The next value as a double (its type's bytes in binary); false at the end or on a bad token.
  bool next(std::uint8_t type, double& v) {
    if (format_ == 0) {
      std::string token;
      if (!(in_ >> token)) return false;
      if (token == "nan" || token == "-nan" || token == "NaN") {
        v = std::numeric_limits<double>::quiet_NaN();
        return true;
      }
      return wholeNumber(token, v);
    }
    const std::size_t n = fieldBytes(type);
    unsigned char b[8] = {};
    if (!in_.read(reinterpret_cast<char*>(b), std::streamsize(n))) return false;
    const bool little = format_ == 1;
    if (!little) std::reverse(b, b + n);
    using F = pcl::PCLPointField;
    switch (type) {
      case F::INT8: v = static_cast<std::int8_t>(b[0]); break;
      case F::UINT8: v = b[0]; break;
      case F::INT16: { std::int16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case F::UINT16: { std::uint16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case F::INT32: { std::int32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case F::UINT32: { std::uint32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case F::FLOAT32: { float x; std::memcpy(&x, b, 4); v = x; break; }
      default: { std::memcpy(&v, b, 8); break; }
    }
    return true;
  }

 private:
  std::istream& in_;
  int format_;  // 0 ascii, 1 little endian, 2 big endian
};

void storeValue(double v, std::uint8_t type, std::uint8_t* at) {
  using F = pcl::PCLPointField;
  switch (type) {
    case F::INT8: { const auto x = static_cast<std::int8_t>(v); std::memcpy(at, &x, 1); break; }
    case F::UINT8: { const auto x = static_cast<std::uint8_t>(v); std::memcpy(at, &x, 1); break; }
    case F::INT16: { const auto x = static_cast<std::int16_t>(v); std::memcpy(at, &x, 2); break; }
    case F::UINT16: { const auto x = static_cast<std::uint16_t>(v); std::memcpy(at, &x, 2); break; }
    case F::INT32: { const auto x = static_cast<std::int32_t>(v); std::memcpy(at, &x, 4); break; }
    case F::UINT32: { const auto x = static_cast<std::uint32_t>(v); std::memcpy(at, &x, 4); break; }
    case F::FLOAT32: { const auto x = static_cast<float>(v); std::memcpy(at, &x, 4); break; }
    default: std::memcpy(at, &v, 8); break;
  }
}

// An integer property value (a colour channel, a list count) as an integer in range.
std::int64_t clampedInteger(double v, std::int64_t lo, std::int64_t hi) {
  if (!(v >= double(lo))) return lo;  // NaN too
  if (v > double(hi)) return hi;
  return static_cast<std::int64_t>(v);
}

Result<pcl::PCLPointCloud2> parsePly(const std::string& path, std::uint64_t headerBytes,
                                     std::uint64_t bodyBytes) {
  HeaderLines lines(path);
  if (!lines.opened()) return makeError(path + ": cannot open for reading");
  auto bad = [&](const std::string& why) { return makeError(path + ": not a readable PLY file (" + why + ")"); };
  std::string line;
  bool longer = false;
  if (!lines.next(line, longer) || line.compare(0, 3, "ply") != 0 ||
      line.find_first_not_of("\r", 3) != std::string::npos)
    return bad("it does not start with 'ply'");
  int format = -1;
  std::vector<PlyElement> elements;
  while (lines.next(line, longer)) {
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword)) continue;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string name;
      words >> name;
      format = name == "ascii" ? 0 : name == "binary_little_endian" ? 1 : name == "binary_big_endian" ? 2 : -1;
      if (format < 0) return bad("unknown format '" + name + "'");
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) return bad("a property before any element");
      PlyProperty p;
      words >> p.type;
      if (p.type == "list") {
        p.countType = p.type;
        words >> p.countType >> p.type;
        if (!plyFieldType(p.countType)) return bad("unknown list count type '" + p.countType + "'");
      }
      words >> p.name;
      if (!plyFieldType(p.type)) return bad("unknown property type '" + p.type + "'");
      elements.back().properties.push_back(p);
    }
  }
  if (format < 0) return bad("no format line");
  std::ifstream in(path, std::ios::binary);
  if (!in.seekg(std::streamoff(headerBytes))) return bad("no data after the header");
  in.imbue(std::locale::classic());
  PlyValues values(in, format);

  pcl::PCLPointCloud2 blob;
  std::vector<int> slot;  // per vertex property: its field, or -1 for a colour channel
  int colourField = -1;
  const std::vector<std::string> channels = {"red", "green", "blue", "alpha"};
  for (const auto& e : elements) {
    if (e.name != "vertex") continue;
    std::uint32_t offset = 0;
    for (const auto& p : e.properties) {
      std::string channel = p.name.rfind("diffuse_", 0) == 0 ? p.name.substr(8) : p.name;
      if (std::find(channels.begin(), channels.end(), channel) != channels.end()) {
        if (colourField < 0) {
          colourField = int(blob.fields.size());
          pcl::PCLPointField f;
          f.name = "rgb", f.offset = offset, f.datatype = pcl::PCLPointField::FLOAT32, f.count = 1;
          blob.fields.push_back(f);
          offset += 4;
        }
        if (channel == "alpha") blob.fields[std::size_t(colourField)].name = "rgba";
        slot.push_back(-1);
        continue;
      }
      pcl::PCLPointField f;
      f.name = p.name, f.offset = offset, f.datatype = plyFieldType(p.type), f.count = 1;
      slot.push_back(int(blob.fields.size()));
      blob.fields.push_back(f);
      offset += std::uint32_t(fieldBytes(f.datatype));
    }
    blob.point_step = offset;
    if (e.count > bodyBytes) return bad("more vertices than the file holds");
    blob.width = std::uint32_t(e.count);
    blob.height = 1;
    blob.row_step = blob.point_step * blob.width;
    blob.data.assign(std::size_t(e.count) * blob.point_step, 0);
    break;
  }
  bool readVertices = false;
  for (const auto& e : elements) {
    const bool vertex = e.name == "vertex" && !readVertices;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      std::uint8_t* point = vertex ? blob.data.data() + i * blob.point_step : nullptr;
      std::uint32_t rgba[4] = {0, 0, 0, 255};
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        double v = 0;
        if (!p.countType.empty()) {  // a list: its count, then as many values
          if (!values.next(plyFieldType(p.countType), v)) return bad("data ends inside element '" + e.name + "'");
          const std::int64_t n = clampedInteger(v, 0, std::int64_t(bodyBytes));
          for (std::int64_t j = 0; j < n; ++j)
            if (!values.next(plyFieldType(p.type), v)) return bad("data ends inside element '" + e.name + "'");
          continue;
        }
        if (!values.next(plyFieldType(p.type), v))
          return bad("data ends or is not a number in " + e.name + " " + std::to_string(i) + ", property '" + p.name + "'");
        if (!point) continue;
        if (slot[k] >= 0) {
          const pcl::PCLPointField& f = blob.fields[std::size_t(slot[k])];
          storeValue(v, f.datatype, point + f.offset);
        } else {
          const std::string channel = p.name.rfind("diffuse_", 0) == 0 ? p.name.substr(8) : p.name;
          const auto c = std::size_t(std::find(channels.begin(), channels.end(), channel) - channels.begin());
          const bool real = plyFieldType(p.type) == pcl::PCLPointField::FLOAT32 ||
                            plyFieldType(p.type) == pcl::PCLPointField::FLOAT64;
          rgba[c] = std::uint32_t(clampedInteger(real ? v * 255.0 : v, 0, 255));
        }
      }
      if (point && colourField >= 0) {
        const std::uint32_t packed = rgba[3] << 24 | rgba[0] << 16 | rgba[1] << 8 | rgba[2];
        std::memcpy(point + blob.fields[std::size_t(colourField)].offset, &packed, 4);
      }
    }
    if (vertex) readVertices = true;
  }
  if (!readVertices) return bad("no vertex element");
  return blob;
}

}  // namespace

Result<pcl::PCLPointCloud2> readPlyBlob(const std::string& path, std::uint64_t maxBytes) {
  if (auto st = checkReadableFile(path, maxBytes); !st) return Error{st.error()};
  if (auto st = refuseUnsafePlyHeader(path); !st) return Error{st.error()};
  // PCL sizes its buffers from the header's element counts: bound them by the file size first.
  // Each element needs at least its properties' bytes (binary) or two characters per property
  // (ASCII: a digit and a separator), so count x that minimum must fit in what follows the header.
  HeaderLines lines(path);
  if (!lines.opened()) return makeError(path + ": cannot open for reading");
  std::string line;
  bool longer = false, ended = false;
  const std::uint64_t fileBytes = std::filesystem::file_size(path);
  static const std::map<std::string, std::uint64_t> typeBytes = {
      {"char", 1},   {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2},  {"uint16", 2}, {"int", 4},    {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  bool ascii = false;
  struct Element {
    std::string name;
    std::uint64_t count = 0, minBytes = 0;
  };
  std::vector<Element> elements;
  // Every header line up to end_header, however many comments come first (PCL reads them all).
  while (lines.next(line, longer)) {
    if (longer) return makeError(path + ": PLY header has a line of more than " + std::to_string(kMaxHeaderLine) + " bytes (corrupt)");
    // The header ends where PCL's does: at a line whose first word is end_header
    // ("end_header\0..." is not one, and PCL reads on past it).
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword)) continue;
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    if (keyword == "format") {
      std::string format;
      words >> format;
      ascii = format == "ascii";
    } else if (keyword == "element") {
      Element e;
      if (!(words >> e.name)) continue;
      if (!(words >> e.count))
        return makeError(path + ": PLY header line '" + line + "' has no element count");
      if (e.count > fileBytes)
        return makeError(path + ": PLY header declares " + std::to_string(e.count) + " " + e.name +
                         " elements, more than the file can hold (truncated or corrupt)");
      elements.push_back(e);
    } else if (keyword == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      if (type == "list") words >> type;  // the list's count type: at least that much per element
      const auto size = typeBytes.find(type);
      elements.back().minBytes += ascii ? 2 : (size == typeBytes.end() ? 1 : size->second);
      if (elements.back().minBytes > 8 * kMaxHeaderLine * 16)  // keeps count x minBytes in 64 bits
        return makeError(path + ": PLY header gives one element too many properties (corrupt)");
    }
  }
  if (!ended) return makeError(path + ": not a readable PLY file (its header has no end_header line)");
  const std::uint64_t headerBytes = lines.offset();
  const std::uint64_t bodyBytes = fileBytes > headerBytes ? fileBytes - headerBytes : 0;
  std::uint64_t needed = 0;
  for (const auto& e : elements) {
    needed += e.count * e.minBytes;  // no overflow: count <= file size, minBytes <= 2^23
    if (needed > bodyBytes)
      return makeError(path + ": PLY header declares " + std::to_string(e.count) + " " + e.name +
                       " elements of " + std::to_string(e.minBytes) + " bytes or more, more than the " +
                       std::to_string(bodyBytes) + " bytes after the header hold (truncated or corrupt)");
  }
  try {
    return parsePly(path, headerBytes, bodyBytes);
  } catch (const std::exception& e) {
    return makeError(path + ": not a readable PLY file (" + e.what() + ")");
  }
}

}  // namespace gw::sensors

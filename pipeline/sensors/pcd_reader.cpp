// PCD files read by Groundwork itself (pcl_io would bring its VTK chain into every command,
// docs/install.md): the header as PCL 1.13 reads it, every declared size checked against what the
// file can hold before anything is allocated, then ascii, binary and binary_compressed (LZF) bodies.
#include "sensors/cloud_blob.h"
#include "sensors/cloud_header_text.h"

#include "core/files.h"
#include "core/numbers.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace gw::sensors {
namespace {

using cloud_text::fieldBytes;
using cloud_text::HeaderLines;
using cloud_text::kMaxHeaderLine;
using cloud_text::saturatingProduct;
using cloud_text::splitWords;
using cloud_text::wholeNumber;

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

// One ASCII value into its field's slot; NaN as PCL writes it ("nan"). False when not a number
// or not one of the field's type (a float32 beyond the float's range, an integer outside its type:
// casting either would be undefined or wrap).
bool storeAscii(const std::string& text, std::uint8_t type, std::uint8_t* at) {
  using F = pcl::PCLPointField;
  if (type == F::FLOAT32 || type == F::FLOAT64) {
    double v = 0;
    if (text == "nan" || text == "NaN" || text == "-nan") v = std::numeric_limits<double>::quiet_NaN();
    else if (!wholeNumber(text, v)) return false;
    if (type == F::FLOAT32) {
      if (std::isfinite(v) && std::abs(v) > double(std::numeric_limits<float>::max())) return false;
      const float f = static_cast<float>(v);
      std::memcpy(at, &f, 4);
    } else {
      std::memcpy(at, &v, 8);
    }
    return true;
  }
  std::int64_t v = 0;
  if (!wholeNumber(text, v)) return false;
  const auto within = [v](std::int64_t lo, std::int64_t hi) { return v >= lo && v <= hi; };
  switch (type) {
    case F::INT8: if (!within(-128, 127)) return false; break;
    case F::UINT8: if (!within(0, 255)) return false; break;
    case F::INT16: if (!within(-32768, 32767)) return false; break;
    case F::UINT16: if (!within(0, 65535)) return false; break;
    case F::INT32: if (!within(-2147483648LL, 2147483647LL)) return false; break;
    default: if (!within(0, 4294967295LL)) return false; break;
  }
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
                           "' is not a number, or is out of the range of field '" + f.name + "'");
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

}  // namespace gw::sensors

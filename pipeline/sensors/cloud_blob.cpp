#include "sensors/cloud_blob.h"

#include <locale.h>

#include "core/files.h"
#include "core/numbers.h"

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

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

// PCL's ASCII readers fall back to atof (a stream whose end was reached once fails every later
// read), and atof reads the thread's LC_NUMERIC: under a decimal-comma locale 0.45 became 0. The
// PCL reads run with the C numeric locale in this thread only (uselocale), whatever the process's.
class CNumericLocale {
 public:
  CNumericLocale() : c_(newlocale(LC_NUMERIC_MASK, "C", static_cast<locale_t>(nullptr))) {
    if (c_) old_ = uselocale(c_);
  }
  ~CNumericLocale() {
    if (!c_) return;
    uselocale(old_);
    freelocale(c_);
  }
  CNumericLocale(const CNumericLocale&) = delete;
  CNumericLocale& operator=(const CNumericLocale&) = delete;

 private:
  locale_t c_;
  locale_t old_ = static_cast<locale_t>(nullptr);
};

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

Result<pcl::PCLPointCloud2> readPcdHeader(const std::string& path, std::uint64_t maxBytes) {
  if (auto st = checkReadableFile(path, maxBytes); !st) return Error{st.error()};
  if (auto st = checkPcdDeclaredSize(path, maxBytes); !st) return Error{st.error()};
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, dataType = 0;
  unsigned int dataIndex = 0;
  try {
    if (reader.readHeader(path, header, origin, orientation, version, dataType, dataIndex) < 0 ||
        header.fields.empty())
      return makeError(path + ": not a readable PCD file (bad or missing header)");
  } catch (const std::exception& e) {
    return makeError(path + ": not a readable PCD file (" + e.what() + ")");
  }
  const std::uint64_t points = std::uint64_t(header.width) * header.height;
  const std::uint64_t bytes = points * std::max<std::uint32_t>(header.point_step, 1);
  if (bytes > maxBytes)
    return makeError(path + ": header declares " + std::to_string(header.width) + "x" +
                     std::to_string(header.height) +
                     " points, more than this reader accepts (corrupt header?)");
  // The points must fit the file before PCL allocates and parses them: binary data as it is,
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
  pcl::PCLPointCloud2 blob;
  try {
    const CNumericLocale cNumbers;
    if (pcl::PCDReader().read(path, blob) < 0)
      return makeError(path + ": cannot read the point data (header declares " +
                       std::to_string(header->width) + "x" + std::to_string(header->height) +
                       " points): file truncated or corrupt");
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
  pcl::PCLPointCloud2 blob;
  try {
    const CNumericLocale cNumbers;
    if (pcl::PLYReader().read(path, blob) < 0) return makeError(path + ": not a readable PLY file");
  } catch (const std::exception& e) {
    return makeError(path + ": not a readable PLY file (" + e.what() + ")");
  }
  return blob;
}

}  // namespace gw::sensors

// PLY files read by Groundwork itself: the header checked against the layouts a scan uses before
// anything is allocated, then the vertex element of an ascii, binary_little_endian or
// binary_big_endian body; other elements are read past.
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

// Whether an ASCII value (a binary one always fits: it was read as that type) can be stored as
// `type` without leaving its range: integers whole-valued or not, but finite and in range; reals
// NaN or within the float's range (an infinity stays one).
bool fitsType(double v, std::uint8_t type) {
  using F = pcl::PCLPointField;
  const auto within = [v](double lo, double hi) { return v >= lo && v <= hi; };  // false for NaN
  switch (type) {
    case F::INT8: return within(-128.0, 127.0);
    case F::UINT8: return within(0.0, 255.0);
    case F::INT16: return within(-32768.0, 32767.0);
    case F::UINT16: return within(0.0, 65535.0);
    case F::INT32: return within(-2147483648.0, 2147483647.0);
    case F::UINT32: return within(0.0, 4294967295.0);
    case F::FLOAT32:
      return std::isnan(v) || std::isinf(v) || std::abs(v) <= double(std::numeric_limits<float>::max());
    default: return true;
  }
}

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
          if (!fitsType(v, f.datatype))
            return bad("the value " + formatGeneral(v, 10) + " of " + e.name + " " + std::to_string(i) + ", property '" +
                       p.name + "', does not fit its type " + p.type);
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
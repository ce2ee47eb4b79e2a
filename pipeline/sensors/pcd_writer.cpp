#include "sensors/pcd_writer.h"

#include "core/files.h"

namespace gw::sensors {

Status writePcdBinary(const std::string& path, const std::vector<PcdColumn>& columns,
                      std::uint32_t points, const std::vector<std::uint8_t>& records) {
  std::size_t step = 0;
  std::string fields, sizes, types, counts;
  for (const auto& c : columns) {
    step += std::size_t(c.size);
    fields += " " + c.name;
    sizes += " " + std::to_string(c.size);
    types += std::string(" ") + c.type;
    counts += " 1";
  }
  if (records.size() != step * points)
    return makeError(path + ": cannot write point cloud (" + std::to_string(records.size()) +
                     " bytes of records for " + std::to_string(points) + " points)");
  std::string text = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + fields +
                     "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts +
                     "\nWIDTH " + std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                     std::to_string(points) + "\nDATA binary\n";
  text.append(reinterpret_cast<const char*>(records.data()), records.size());
  return writeFile(path, text);
}

}  // namespace gw::sensors

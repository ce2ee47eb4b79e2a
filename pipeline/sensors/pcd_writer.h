// Writes binary PCD files (PCD v0.7, DATA binary) as PCL's savePCDFileBinary does, without pcl_io
// (docs/install.md: its VTK chain stays out of the headless commands).
#pragma once

#include "core/result.h"

#include <cstdint>
#include <string>
#include <vector>

namespace gw::sensors {

struct PcdColumn {
  std::string name;  // x, y, z, label, ...
  char type = 'F';   // F float, U unsigned, I signed
  int size = 4;      // bytes: 1, 2, 4 or 8
};

// `records` holds `points` records of the columns' sizes, packed in column order.
Status writePcdBinary(const std::string& path, const std::vector<PcdColumn>& columns,
                      std::uint32_t points, const std::vector<std::uint8_t>& records);

}  // namespace gw::sensors

// The workspace box's text form (`--workspace`, the settings).
#include "segmentation/segmentation.h"

#include <clocale>
#include <cmath>
#include <sstream>

namespace gw::segmentation {

Result<WorkspaceBox> parseWorkspace(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  std::string field;
  while (std::getline(in, field, ',')) {
    std::istringstream number(field);
    number.imbue(std::locale::classic());
    double x = 0;
    if (!(number >> x) || !(number >> std::ws).eof() || !std::isfinite(x))
      return makeError("workspace: \"" + field + "\" is not a number (expected xmin,ymin,zmin,xmax,ymax,zmax in metres)");
    v.push_back(x);
  }
  if (v.size() != 6)
    return makeError("workspace: expected 6 numbers xmin,ymin,zmin,xmax,ymax,zmax (metres), got " + std::to_string(v.size()));
  WorkspaceBox box{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
  for (int a = 0; a < 3; ++a)
    if (!(box.min[a] < box.max[a]))
      return makeError("workspace: each minimum must be below its maximum (" + text + ")");
  return box;
}

}  // namespace gw::segmentation

#include "document/colour_scale.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace gw::document {
namespace {

// Control points of the scale, evenly spaced over [0, 1].
constexpr std::array<std::array<double, 3>, 9> kStops{{{48, 18, 59},
                                                       {65, 105, 225},
                                                       {30, 170, 240},
                                                       {40, 210, 150},
                                                       {120, 230, 60},
                                                       {210, 220, 40},
                                                       {250, 160, 30},
                                                       {225, 75, 20},
                                                       {122, 4, 3}}};

}  // namespace

void scaleRgb(double t, unsigned char rgb[3]) {
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * static_cast<double>(kStops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = static_cast<unsigned char>(std::lround(kStops[i][c] * (1 - f) + kStops[i + 1][c] * f));
}

}  // namespace gw::document

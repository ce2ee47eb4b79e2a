#include "loop/redact.h"

#include "core/numbers.h"

#include <cmath>
#include <regex>

namespace gw::loop {

namespace {

// A number as models and our own messages write them, with an optional unit right after it.
const char* const kNumber = R"((-?\d+(?:\.\d+)?)\s*(mm|cm|m)?)";

double metres(const std::string& number, const std::string& unit) {
  const double v = parseDouble(number).value_or(0);
  if (unit == "mm") return v / 1000;
  if (unit == "cm") return v / 100;
  return v;
}

int decimalsOf(const std::string& number) {
  const auto dot = number.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(number.size() - dot - 1);
}

}  // namespace

std::vector<HiddenPoint> hiddenPoints(const plan::Scene& scene) {
  std::vector<HiddenPoint> out;
  for (const auto& o : scene.objects) {
    out.push_back({o.name, o.marker});
    for (const auto& c : o.candidates) out.push_back({o.name, c.base});
    if (o.extent) {
      const auto& e = *o.extent;
      for (int corner = 0; corner < 8; ++corner)
        out.push_back({o.name, Eigen::Vector3d(corner & 1 ? e.max.x() : e.min.x(), corner & 2 ? e.max.y() : e.min.y(),
                                               corner & 4 ? e.max.z() : e.min.z())});
    }
  }
  return out;
}

std::string redactCoordinates(const std::string& text, const std::vector<HiddenPoint>& hidden, double nearM) {
  if (hidden.empty()) return text;
  const std::string n = kNumber;
  static const std::regex vector(R"([\[\(]\s*)" + n + R"(\s*,\s*)" + n + R"((?:\s*,\s*)" + n + R"()?\s*[\]\)](?:\s*(mm|cm|m)\b)?)");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), vector);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::string unitAfter = m[7].str();
    auto coordinate = [&](int k) { return metres(m[2 * k + 1].str(), m[2 * k + 2].matched ? m[2 * k + 2].str() : unitAfter); };
    const bool three = m[5].matched;
    Eigen::Vector3d p(coordinate(0), coordinate(1), three ? coordinate(2) : 0.0);
    std::string name;
    double best = nearM;
    for (const auto& h : hidden) {
      const double d = three ? (h.point - p).norm() : (h.point.head<2>() - p.head<2>()).norm();
      if (d <= best) best = d, name = h.name;
    }
    out += text.substr(last, static_cast<std::size_t>(m.position(0)) - last);
    out += name.empty() ? "a position" : "the " + name + "'s position";
    last = static_cast<std::size_t>(m.position(0) + m.length(0));
  }
  out += text.substr(last);
  // Lone decimals that spell out a hidden coordinate to the digits written.
  static const std::regex lone(R"((^|[^0-9.])(-?\d+\.\d+))");
  std::string result;
  last = 0;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), lone); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::string number = m[2].str();
    const int decimals = decimalsOf(number);
    const double v = parseDouble(number).value_or(1e9);
    const double half = 0.5 * std::pow(10.0, -decimals) + 1e-12;
    bool leaks = decimals >= 2;
    if (leaks) {
      leaks = false;
      for (const auto& h : hidden)
        for (int axis = 0; axis < 3 && !leaks; ++axis) leaks = std::fabs(h.point[axis] - v) <= half;
    }
    if (!leaks) continue;
    result += out.substr(last, static_cast<std::size_t>(m.position(2)) - last) + "(coordinate withheld)";
    last = static_cast<std::size_t>(m.position(2) + m.length(2));
  }
  result += out.substr(last);
  return result;
}

void redactTurn(VlmTurn& turn, const std::vector<HiddenPoint>& hidden) {
  turn.feedback = redactCoordinates(turn.feedback, hidden);
  for (auto& h : turn.history) h.feedback = redactCoordinates(h.feedback, hidden);
  for (auto& k : turn.knownCorrections) k = redactCoordinates(k, hidden);
  turn.roi.reset();
}

}  // namespace gw::loop

// Coordinates kept from a system that must not see where objects are (the no-2D ablation): the
// feedback, corrections, earlier rounds' feedback and known corrections that the loop sends back
// to the model name the object a coordinate lies at instead of giving the coordinate, and no
// region-of-interest measurement goes back at all.
#pragma once

#include "loop/loop.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace gw::loop {

struct HiddenPoint {
  std::string name;  // the object it belongs to
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

// Every point the scene would give away: each object's marker, candidates and extent corners.
std::vector<HiddenPoint> hiddenPoints(const plan::Scene& scene);

// Replaces each written vector of two or three numbers ("[0.39, 0.45, 0.22]", "(39, 45, 22) cm")
// by "the <name>'s position" for the nearest hidden point within `nearM`, else "a position", and
// each lone decimal number equal (to the printed digits) to a coordinate of a hidden point by
// "(coordinate withheld)".
std::string redactCoordinates(const std::string& text, const std::vector<HiddenPoint>& hidden, double nearM = 0.15);

// The turn with its feedback, history feedback and known corrections redacted, and no ROI.
void redactTurn(VlmTurn& turn, const std::vector<HiddenPoint>& hidden);

}  // namespace gw::loop

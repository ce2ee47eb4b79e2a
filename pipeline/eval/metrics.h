// The paper's four evaluation metrics on one trial: mIoU of 3D localisation, ROUGE-L of the step
// sequence against the reference, Executability and Task Success. Pure functions of the ground
// truth, the plan and the verifier's report.
#pragma once

#include "plan/plan.h"
#include "plan/verifier.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gw::eval {

// ---- mIoU ----------------------------------------------------------------------------------
// The paper: mIoU = (1/K) sum_k |P_k ∩ G_k| / |P_k ∪ G_k| over the task's objects, counting an
// object only when its localisation error is under 0.2 (else its IoU is 0).
// Our choices:
//  - G_k: the object's exact visible surface points (truth.json), occupied voxels of 1 cm.
//  - P_k: a system gives one coordinate per object (its scene_description, or the markers it was
//    shown), not a mask, so its predicted points are G_k moved by its error e = predicted -
//    reference point (the visible surface point nearest the true mask centroid, where a perfect
//    marker lies). IoU then falls from 1 as the error grows, at the scale of the voxel.
//  - The error's unit: the object's size, the diagonal of the bounding box of G_k, so 0.2 means
//    "off by a fifth of the object" for a 30 cm stand as for a 16 cm headphone. |e| / size >= 0.2
//    gives IoU 0; an object the system did not name gives 0.
inline constexpr double kIouVoxelM = 0.01;
inline constexpr double kLocalisationLimit = 0.2;

struct ObjectTruth {
  std::string name;
  std::vector<Eigen::Vector3d> points;  // visible surface, base frame
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
};

double objectSize(const std::vector<Eigen::Vector3d>& points);  // bounding-box diagonal, metres
// IoU of the voxel sets of `points` and `points + shift`.
double shiftedIou(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& shift,
                  double voxel = kIouVoxelM);
double localisationIou(const ObjectTruth& truth, const std::optional<Eigen::Vector3d>& predicted);
// Mean over `truths`; `predicted` maps object names (compared case-blind, plurals ignored) to
// positions. 0 when `truths` is empty.
double meanIou(const std::vector<ObjectTruth>& truths,
               const std::map<std::string, Eigen::Vector3d>& predicted);

// ---- ROUGE-L -------------------------------------------------------------------------------
// ROUGE-L = 2 LCS(P, G) / (|P| + |G|) over the token sequences of the predicted plan P and the
// reference plan G (the F-measure with beta = 1); 1 when both are empty.
// Tokenisation, one token per step: "move_to:<place>", where <place> is the nearest named place
// (truth.json's places: each object's grasp point, "above <it>", the hook, the destination, the
// hand, ...) within 5 cm of the target, else "free" ("move_to:<object>" for move_to('object'));
// "grasp" (what it closes on follows from where the gripper is), "release", "rotate"; a step that
// does not parse is "invalid:<function>".
struct NamedPlace {
  std::string name;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};
inline constexpr double kPlaceRadiusM = 0.05;

std::size_t lcsLength(const std::vector<std::string>& a, const std::vector<std::string>& b);
double rougeL(const std::vector<std::string>& predicted, const std::vector<std::string>& reference);
std::vector<std::string> stepTokens(const plan::Plan& plan, const std::vector<NamedPlace>& places,
                                    double radius = kPlaceRadiusM);

// ---- Executability and TSR -----------------------------------------------------------------
// Executability: the share of the plan's commands that parse and run on the simulated arm (the
// verifier's preconditions with the arm's reach: IK within the joint limits per move_to); 0 for a
// plan with no steps. TSR: a trial succeeds only if every step runs without failure and the goal
// holds (the symbolic simulation's final state); the rate is the mean over trials.
double executability(const plan::Verification& v);
bool trialSucceeded(const plan::Verification& v);

}  // namespace gw::eval

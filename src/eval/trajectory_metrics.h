#pragma once
// Trajectory accuracy of associated pose pairs (index i of gt and est is the same
// instant, see io/trajectory_association.h):
//  * ATE: per pose || c_gt - S(c_est) || of camera centres after aligning the
//    estimate's centres onto the ground truth (evo_ape's translation part).
//  * RPE: per frame pair (i, i + delta) the error of the relative motion,
//    E = (G_i^-1 G_j)^-1 (P_i^-1 P_j) with P the aligned estimate (so a Sim(3)
//    estimate is compared at the right scale): translation ||t(E)|| and rotation
//    angle(R(E)) in degrees (evo_rpe with --delta in frames).
#include <vector>

#include "eval/error_stats.h"
#include "eval/umeyama.h"
#include "io/pose_conventions.h"

namespace vge::eval {

struct AteResult {
  Sim3 alignment;               // estimate -> ground truth
  ErrorStats stats;             // metres (ground-truth units)
  std::vector<double> errors;   // per pose
};

// EvalError when the lists differ in length or are empty / degenerate for the alignment.
AteResult compute_ate(const std::vector<io::CameraToWorld>& gt, const std::vector<io::CameraToWorld>& est,
                      AlignMode mode);

struct RpeResult {
  int delta = 1;
  ErrorStats translation;  // ground-truth units
  ErrorStats rotation_deg;
};

// `est_aligned` is the estimate already moved by the ATE alignment. delta >= 1.
RpeResult compute_rpe(const std::vector<io::CameraToWorld>& gt, const std::vector<io::CameraToWorld>& est_aligned,
                      int delta = 1);

// Angle of a rotation matrix in degrees, robust near 0 and 180.
double rotation_angle_deg(const Eigen::Matrix3d& R);

std::vector<Eigen::Vector3d> centres(const std::vector<io::CameraToWorld>& poses);

}  // namespace vge::eval

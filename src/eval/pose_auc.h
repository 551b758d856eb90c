#pragma once
// Camera pose accuracy exactly as VGGT's evaluation computes it
// (evaluation/test_co3d.py: se3_to_relative_pose_error, calculate_auc_np):
//  * every frame pair i < j, relative pose T_ij = T_cw,i * T_cw,j^-1 (world-to-camera),
//    for ground truth and estimate;
//  * RRE: angle between the relative rotations, via quaternions:
//    acos(1 - 2 * max(1 - <q_gt, q_est>^2, 1e-15)), degrees;
//  * RTE: angle between the relative translation directions, sign-agnostic:
//    acos(sqrt(1 - max(1 - <t_gt, t_est>^2, 1e-15))) for unit t, degrees (so in [0, 90];
//    a zero translation gives 90);
//  * RRA@tau / RTA@tau: fraction of pairs with error < tau;
//  * AUC@T: the per-pair max(RRE, RTE) binned into 1-degree bins [0,1), ..., [T-1, T]
//    (numpy.histogram: last bin closed, errors beyond T counted nowhere), divided by
//    the pair count, and AUC = mean of the cumulative histogram.
// Scale- and gauge-free: no alignment is needed.
#include <vector>

#include "io/pose_conventions.h"

namespace vge::eval {

struct PairErrors {
  std::vector<double> rotation_deg, translation_deg;  // one per pair (i < j), row-major over i
};

// EvalError unless both lists have the same length >= 2.
PairErrors relative_pose_errors(const std::vector<io::WorldToCamera>& gt, const std::vector<io::WorldToCamera>& est);

// AUC@max_threshold_deg (an integer number of 1-degree bins, >= 1), in [0, 1].
double pose_auc(const PairErrors& errors, int max_threshold_deg);
// Fraction of values strictly below threshold.
double fraction_below(const std::vector<double>& errors, double threshold);

struct PoseAccuracy {
  double auc30 = 0, auc15 = 0, auc5 = 0, auc3 = 0;
  double rra5 = 0, rta5 = 0, rra15 = 0, rta15 = 0, rra30 = 0, rta30 = 0;
  size_t pairs = 0;
};
PoseAccuracy pose_accuracy(const std::vector<io::WorldToCamera>& gt, const std::vector<io::WorldToCamera>& est);

}  // namespace vge::eval

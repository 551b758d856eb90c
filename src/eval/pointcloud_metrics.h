#pragma once
// Point-cloud reconstruction quality after Sim(3) alignment, as VGGT / DUSt3R /
// Pi3 evaluate multi-view reconstruction (mv_recon accuracy / completion):
//  * accuracy:     for each predicted point, the distance to the nearest ground-truth point;
//  * completeness: for each ground-truth point, the distance to the nearest predicted point;
//  * Chamfer distance: (mean accuracy + mean completeness) / 2.
// Optionally, with a distance threshold tau (ETH3D / Tanks and Temples style):
// precision = share of accuracy distances < tau, recall = share of completeness
// distances < tau, F-score = their harmonic mean. Nearest neighbours by k-d tree.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "eval/umeyama.h"

namespace vge::eval {

struct CloudComparison {
  size_t predicted_points = 0, gt_points = 0;
  double accuracy_mean = 0, accuracy_median = 0;
  double completeness_mean = 0, completeness_median = 0;
  double chamfer = 0;
  std::optional<double> threshold, precision, recall, fscore;
};

// Both clouds in the same frame already. EvalError when either is empty.
CloudComparison compare_point_clouds(const std::vector<Eigen::Vector3d>& predicted,
                                     const std::vector<Eigen::Vector3d>& gt, std::optional<double> threshold = {});

// Moves `predicted` by `alignment` (e.g. the Sim(3) of the camera centres, or of
// corresponding points via umeyama_alignment) and compares.
CloudComparison compare_point_clouds(const std::vector<Eigen::Vector3d>& predicted, const Sim3& alignment,
                                     const std::vector<Eigen::Vector3d>& gt, std::optional<double> threshold = {});

// Distance from each query point to its nearest neighbour in `cloud` (k-d tree).
std::vector<double> nearest_distances(const std::vector<Eigen::Vector3d>& cloud,
                                      const std::vector<Eigen::Vector3d>& queries);

}  // namespace vge::eval

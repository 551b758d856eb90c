#pragma once
// How well a subset of cameras covers all cameras of a sequence, from ground-truth
// poses alone, so selection strategies can be compared before any model runs.
// A frame that is far from every chosen camera -- in position or in viewing
// direction -- is the part of the scene a reconstruction from the subset sees worst.
//
// Pose-space distance between cameras a and b (unitless, each term in [0, 1]):
//   d(a, b) = ||c_a - c_b|| / D  +  angle(R_a^T R_b) / 180 deg
// with D the diameter of all camera centres (largest pairwise distance), so
// sequences of any size and unit compare.
// Covering radius = max over all cameras of the distance to the nearest chosen one
// (the quantity k-center minimises); the mean of that nearest distance is reported
// too, since the maximum hinges on a single frame.
#include <vector>

#include "io/pose_conventions.h"

namespace vge::eval {

struct Coverage {
  double pose_radius = 0;          // max_i min_j d(i, j)
  double pose_mean = 0;            // mean_i min_j d(i, j)
  double position_radius = 0;      // max_i min_j ||c_i - c_j||, ground-truth units
  double position_radius_rel = 0;  // position_radius / D
  double rotation_radius_deg = 0;  // max_i min_j angle(R_i, R_j)
};

// `chosen` indexes `all`; EvalError when it is empty or out of range.
Coverage subset_coverage(const std::vector<io::CameraToWorld>& all, const std::vector<int>& chosen);

// Largest pairwise distance between camera centres (0 for fewer than 2).
double centre_diameter(const std::vector<io::CameraToWorld>& all);

}  // namespace vge::eval

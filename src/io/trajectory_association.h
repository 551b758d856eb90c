#pragma once
// Timestamp association of two pose streams, as the TUM RGB-D tools do it
// (associate.py / evaluate_ate.py): every pair whose stamps differ by at most
// max_dt is a candidate; candidates are taken greedily from the smallest
// difference up, each stamp used at most once. evo's nearest-stamp matching gives
// the same pairs whenever the denser stream is regular (our test cases); unlike
// it, this never pairs one ground-truth pose with two estimates.
//
// The optional interpolation instead resamples the ground truth at each estimate
// stamp: linear in position, slerp in rotation, between the two ground-truth
// samples around it when they are at most max_dt apart (never extrapolated).
#include <cstddef>
#include <optional>
#include <vector>

#include "io/trajectory.h"

namespace vge::io {

struct AssociationOptions {
  double max_dt = 0.02;      // seconds; the TUM tools' default (evo uses 0.01)
  bool interpolate = false;  // resample the ground truth instead of nearest matching
};

struct StampMatch {
  size_t a = 0, b = 0;  // indices into the two stamp lists
};

// Matches sorted by `a`. The lists need not be sorted. max_dt < 0 throws vge::Error.
std::vector<StampMatch> associate_stamps(const std::vector<double>& a, const std::vector<double>& b, double max_dt);

// The pose of `trajectory` at `stamp` by interpolation between samples at most
// max_gap apart (an exact stamp needs no neighbour); nullopt outside or across a gap.
// The trajectory's stamps must be increasing.
std::optional<CameraToWorld> interpolate_pose(const Trajectory& trajectory, double stamp, double max_gap);

// Ground truth and estimate at common stamps (the estimate's stamps).
struct AssociatedPoses {
  std::vector<double> stamps;
  std::vector<CameraToWorld> gt, est;
  std::vector<size_t> gt_index, est_index;  // gt_index is the nearer sample when interpolating
  size_t size() const { return stamps.size(); }
};

AssociatedPoses associate(const Trajectory& gt, const Trajectory& est, const AssociationOptions& options);

}  // namespace vge::io

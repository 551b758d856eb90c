#include "io/trajectory_association.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <tuple>

#include "vggt_edge/error.h"

namespace vge::io {

namespace {

std::vector<size_t> order_by_stamp(const std::vector<double>& stamps) {
  std::vector<size_t> order(stamps.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return stamps[i] < stamps[j]; });
  return order;
}

CameraToWorld lerp_slerp(const CameraToWorld& p0, const CameraToWorld& p1, double w) {
  const Eigen::Quaterniond q0(p0.T.linear()), q1(p1.T.linear());
  CameraToWorld out;
  out.T.linear() = q0.slerp(w, q1).toRotationMatrix();
  out.T.translation() = (1 - w) * p0.T.translation() + w * p1.T.translation();
  return out;
}

}  // namespace

std::vector<StampMatch> associate_stamps(const std::vector<double>& a, const std::vector<double>& b, double max_dt) {
  if (!(max_dt >= 0)) throw Error("association: max time difference must be >= 0, got " + std::to_string(max_dt));
  const auto b_order = order_by_stamp(b);
  std::vector<double> b_sorted(b.size());
  for (size_t k = 0; k < b.size(); ++k) b_sorted[k] = b[b_order[k]];

  // Candidates (|dt|, a, b). The comparison is exactly evo's `abs(tb - ta) <= max_diff`
  // (no tolerance), so a pair right at the window edge is decided the same way.
  std::vector<std::tuple<double, size_t, size_t>> candidates;
  for (size_t i = 0; i < a.size(); ++i) {
    // Start a little before the window: the exact test below decides membership.
    auto k = static_cast<size_t>(std::lower_bound(b_sorted.begin(), b_sorted.end(), a[i] - max_dt - 1e-6) -
                                 b_sorted.begin());
    for (; k < b_sorted.size() && b_sorted[k] <= a[i] + max_dt + 1e-6; ++k) {
      const double dt = std::abs(b_sorted[k] - a[i]);
      if (dt <= max_dt) candidates.emplace_back(dt, i, b_order[k]);
    }
  }
  std::sort(candidates.begin(), candidates.end());  // ties broken by index: deterministic
  std::vector<char> a_used(a.size(), 0), b_used(b.size(), 0);
  std::vector<StampMatch> matches;
  for (const auto& [dt, i, j] : candidates) {
    if (a_used[i] || b_used[j]) continue;
    a_used[i] = b_used[j] = 1;
    matches.push_back({i, j});
  }
  std::sort(matches.begin(), matches.end(), [](const StampMatch& x, const StampMatch& y) { return x.a < y.a; });
  return matches;
}

std::optional<CameraToWorld> interpolate_pose(const Trajectory& trajectory, double stamp, double max_gap) {
  const auto& s = trajectory.stamps;
  const auto hi = std::lower_bound(s.begin(), s.end(), stamp);
  if (hi != s.end() && *hi == stamp) return trajectory.poses[static_cast<size_t>(hi - s.begin())];
  if (hi == s.begin() || hi == s.end()) return std::nullopt;  // never extrapolate
  const auto i1 = static_cast<size_t>(hi - s.begin()), i0 = i1 - 1;
  if (s[i1] - s[i0] > max_gap) return std::nullopt;
  const double w = (stamp - s[i0]) / (s[i1] - s[i0]);
  return lerp_slerp(trajectory.poses[i0], trajectory.poses[i1], w);
}

AssociatedPoses associate(const Trajectory& gt, const Trajectory& est, const AssociationOptions& options) {
  AssociatedPoses out;
  if (!options.interpolate) {
    for (const auto& m : associate_stamps(gt.stamps, est.stamps, options.max_dt)) {
      out.stamps.push_back(est.stamps[m.b]);
      out.gt.push_back(gt.poses[m.a]);
      out.est.push_back(est.poses[m.b]);
      out.gt_index.push_back(m.a);
      out.est_index.push_back(m.b);
    }
    return out;
  }
  if (!(options.max_dt >= 0)) throw Error("association: max time difference must be >= 0");
  Trajectory sorted;  // interpolation needs increasing stamps
  const auto order = order_by_stamp(gt.stamps);
  for (size_t k : order) sorted.push_back(gt.stamps[k], gt.poses[k]);
  for (size_t j = 0; j < est.size(); ++j) {
    const auto pose = interpolate_pose(sorted, est.stamps[j], options.max_dt);
    if (!pose) continue;
    const auto hi = std::lower_bound(sorted.stamps.begin(), sorted.stamps.end(), est.stamps[j]);
    size_t k = static_cast<size_t>(hi - sorted.stamps.begin());
    if (k == sorted.size() || (k > 0 && est.stamps[j] - sorted.stamps[k - 1] < sorted.stamps[k] - est.stamps[j])) --k;
    out.stamps.push_back(est.stamps[j]);
    out.gt.push_back(*pose);
    out.est.push_back(est.poses[j]);
    out.gt_index.push_back(order[k]);
    out.est_index.push_back(j);
  }
  return out;
}

}  // namespace vge::io

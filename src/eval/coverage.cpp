#include "eval/coverage.h"

#include <algorithm>
#include <limits>
#include <string>

#include "eval/trajectory_metrics.h"
#include "eval/umeyama.h"

namespace vge::eval {

double centre_diameter(const std::vector<io::CameraToWorld>& all) {
  double d = 0;
  for (size_t i = 0; i < all.size(); ++i)
    for (size_t j = i + 1; j < all.size(); ++j) d = std::max(d, (all[i].centre() - all[j].centre()).norm());
  return d;
}

Coverage subset_coverage(const std::vector<io::CameraToWorld>& all, const std::vector<int>& chosen) {
  if (chosen.empty()) throw EvalError("coverage of an empty selection");
  for (int c : chosen)
    if (c < 0 || size_t(c) >= all.size())
      throw EvalError("selected frame " + std::to_string(c) + " is outside 0.." + std::to_string(all.size() - 1));
  const double diameter = centre_diameter(all);
  const double inv_d = diameter > 0 ? 1.0 / diameter : 0.0;  // all centres equal: position terms vanish
  Coverage cov;
  double sum = 0;
  for (const auto& p : all) {
    double best_pose = std::numeric_limits<double>::infinity();
    double best_pos = best_pose, best_rot = best_pose;
    for (int c : chosen) {
      const double dp = (p.centre() - all[size_t(c)].centre()).norm();
      const double dr = rotation_angle_deg(p.rotation().transpose() * all[size_t(c)].rotation());
      best_pose = std::min(best_pose, dp * inv_d + dr / 180.0);
      best_pos = std::min(best_pos, dp);
      best_rot = std::min(best_rot, dr);
    }
    cov.pose_radius = std::max(cov.pose_radius, best_pose);
    cov.position_radius = std::max(cov.position_radius, best_pos);
    cov.rotation_radius_deg = std::max(cov.rotation_radius_deg, best_rot);
    sum += best_pose;
  }
  cov.pose_mean = sum / double(all.size());
  cov.position_radius_rel = cov.position_radius * inv_d;
  return cov;
}

}  // namespace vge::eval

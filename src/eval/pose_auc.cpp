#include "eval/pose_auc.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "eval/umeyama.h"

namespace vge::eval {

namespace {

constexpr double kEps = 1e-15;  // VGGT's clamp
constexpr double kDeg = 180.0 / std::numbers::pi;

double rotation_error_deg(const Eigen::Matrix3d& Rgt, const Eigen::Matrix3d& Rest) {
  const Eigen::Quaterniond qg(Rgt), qe(Rest);
  const double dot = qg.coeffs().dot(qe.coeffs());  // component order is irrelevant for the dot
  const double loss = std::max(1 - dot * dot, kEps);
  return std::acos(1 - 2 * loss) * kDeg;
}

double translation_error_deg(const Eigen::Vector3d& tgt, const Eigen::Vector3d& test) {
  const Eigen::Vector3d a = tgt / (tgt.norm() + kEps), b = test / (test.norm() + kEps);
  const double dot = a.dot(b);
  const double loss = std::max(1 - dot * dot, kEps);
  double err = std::acos(std::sqrt(1 - loss));
  if (!std::isfinite(err)) err = 1e6;  // VGGT's default_err (radians)
  err *= kDeg;
  return std::min(err, std::abs(180 - err));  // direction sign ambiguity, as VGGT
}

}  // namespace

PairErrors relative_pose_errors(const std::vector<io::WorldToCamera>& gt, const std::vector<io::WorldToCamera>& est) {
  if (gt.size() != est.size())
    throw EvalError("pose AUC needs associated poses: " + std::to_string(gt.size()) + " vs " + std::to_string(est.size()));
  if (gt.size() < 2) throw EvalError("pose AUC needs at least 2 frames");
  PairErrors out;
  for (size_t i = 0; i < gt.size(); ++i)
    for (size_t j = i + 1; j < gt.size(); ++j) {
      const Eigen::Isometry3d rg = gt[i].T * gt[j].T.inverse(), re = est[i].T * est[j].T.inverse();
      out.rotation_deg.push_back(rotation_error_deg(rg.linear(), re.linear()));
      out.translation_deg.push_back(translation_error_deg(rg.translation(), re.translation()));
    }
  return out;
}

double pose_auc(const PairErrors& errors, int max_threshold_deg) {
  if (max_threshold_deg < 1) throw EvalError("AUC threshold must be >= 1 degree");
  const size_t n = errors.rotation_deg.size();
  if (n == 0 || errors.translation_deg.size() != n) throw EvalError("AUC: no pair errors");
  std::vector<double> hist(size_t(max_threshold_deg), 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double e = std::max(errors.rotation_deg[i], errors.translation_deg[i]);
    if (!(e >= 0) || e > max_threshold_deg) continue;
    const size_t bin = std::min(size_t(e), size_t(max_threshold_deg - 1));  // e == T lands in the last bin
    hist[bin] += 1;
  }
  double cumulative = 0, sum = 0;
  for (double h : hist) {
    cumulative += h / double(n);
    sum += cumulative;
  }
  return sum / double(max_threshold_deg);
}

double fraction_below(const std::vector<double>& errors, double threshold) {
  if (errors.empty()) return 0;
  return double(std::count_if(errors.begin(), errors.end(), [&](double e) { return e < threshold; })) /
         double(errors.size());
}

PoseAccuracy pose_accuracy(const std::vector<io::WorldToCamera>& gt, const std::vector<io::WorldToCamera>& est) {
  const auto e = relative_pose_errors(gt, est);
  PoseAccuracy a;
  a.pairs = e.rotation_deg.size();
  a.auc30 = pose_auc(e, 30);
  a.auc15 = pose_auc(e, 15);
  a.auc5 = pose_auc(e, 5);
  a.auc3 = pose_auc(e, 3);
  a.rra5 = fraction_below(e.rotation_deg, 5);
  a.rta5 = fraction_below(e.translation_deg, 5);
  a.rra15 = fraction_below(e.rotation_deg, 15);
  a.rta15 = fraction_below(e.translation_deg, 15);
  a.rra30 = fraction_below(e.rotation_deg, 30);
  a.rta30 = fraction_below(e.translation_deg, 30);
  return a;
}

}  // namespace vge::eval

#include "eval/trajectory_metrics.h"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

namespace vge::eval {

std::vector<Eigen::Vector3d> centres(const std::vector<io::CameraToWorld>& poses) {
  std::vector<Eigen::Vector3d> c;
  c.reserve(poses.size());
  for (const auto& p : poses) c.push_back(p.centre());
  return c;
}

double rotation_angle_deg(const Eigen::Matrix3d& R) {
  // Through the quaternion: acos of the trace loses half the digits near 0.
  const Eigen::Quaterniond q(R);
  const double angle = 2 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return angle * 180.0 / std::numbers::pi;
}

AteResult compute_ate(const std::vector<io::CameraToWorld>& gt, const std::vector<io::CameraToWorld>& est,
                      AlignMode mode) {
  if (gt.size() != est.size())
    throw EvalError("ATE needs associated poses: " + std::to_string(gt.size()) + " ground truth vs " +
                    std::to_string(est.size()) + " estimated");
  if (gt.empty()) throw EvalError("ATE: no associated poses");
  const auto g = centres(gt), e = centres(est);
  AteResult r;
  r.alignment = umeyama_alignment(e, g, mode);
  r.errors.reserve(g.size());
  for (size_t i = 0; i < g.size(); ++i) r.errors.push_back((g[i] - r.alignment(e[i])).norm());
  r.stats = summarize(r.errors);
  return r;
}

RpeResult compute_rpe(const std::vector<io::CameraToWorld>& gt, const std::vector<io::CameraToWorld>& est_aligned,
                      int delta) {
  if (gt.size() != est_aligned.size()) throw EvalError("RPE needs associated poses of equal count");
  if (delta < 1) throw EvalError("RPE delta must be >= 1 frame, got " + std::to_string(delta));
  RpeResult r;
  r.delta = delta;
  std::vector<double> trans, rot;
  for (size_t i = 0; i + size_t(delta) < gt.size(); ++i) {
    const size_t j = i + size_t(delta);
    const Eigen::Isometry3d dg = gt[i].T.inverse() * gt[j].T;
    const Eigen::Isometry3d de = est_aligned[i].T.inverse() * est_aligned[j].T;
    const Eigen::Isometry3d E = dg.inverse() * de;
    trans.push_back(E.translation().norm());
    rot.push_back(rotation_angle_deg(E.linear()));
  }
  r.translation = summarize(trans);
  r.rotation_deg = summarize(rot);
  return r;
}

}  // namespace vge::eval

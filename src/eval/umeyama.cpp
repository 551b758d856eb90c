#include "eval/umeyama.h"

#include <Eigen/SVD>
#include <limits>

namespace vge::eval {

io::CameraToWorld Sim3::operator()(const io::CameraToWorld& pose) const {
  io::CameraToWorld out;
  out.T.linear() = R * pose.T.linear();
  out.T.translation() = (*this)(Eigen::Vector3d(pose.T.translation()));
  return out;
}

AlignMode parse_align_mode(const std::string& s) {
  if (s == "none") return AlignMode::none;
  if (s == "se3") return AlignMode::se3;
  if (s == "sim3") return AlignMode::sim3;
  throw UsageError("alignment must be none, se3 or sim3, got '" + s + "'");
}

const char* align_mode_name(AlignMode m) {
  switch (m) {
    case AlignMode::none: return "none";
    case AlignMode::se3: return "se3";
    case AlignMode::sim3: return "sim3";
  }
  return "?";
}

Sim3 umeyama_alignment(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                       AlignMode mode) {
  if (from.size() != to.size())
    throw EvalError("alignment needs corresponding points: " + std::to_string(from.size()) + " vs " +
                    std::to_string(to.size()));
  if (mode == AlignMode::none) return {};
  const size_t n = from.size();
  if (n < 3) throw EvalError("alignment needs at least 3 corresponding positions, got " + std::to_string(n));

  // Means, variance of `from` and the cross-covariance (Umeyama eqs. 34-38).
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero(), mean_y = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean_x += from[i];
    mean_y += to[i];
  }
  mean_x /= double(n);
  mean_y /= double(n);
  double sigma_x = 0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dx = from[i] - mean_x;
    sigma_x += dx.squaredNorm();
    cov += (to[i] - mean_y) * dx.transpose();
  }
  sigma_x /= double(n);
  cov /= double(n);

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < 3; ++i) rank += d[i] > std::numeric_limits<double>::epsilon();
  if (rank < 2)
    throw EvalError("alignment is degenerate: the " + std::to_string(n) + " positions are (nearly) collinear or equal");

  // Reflection guard (eq. 43), rotation (eq. 40), scale and translation (eqs. 41-42).
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Sim3 out;
  out.R = svd.matrixU() * S * svd.matrixV().transpose();
  out.scale = mode == AlignMode::sim3 ? (d.asDiagonal() * S).trace() / sigma_x : 1.0;
  out.t = mean_y - out.scale * (out.R * mean_x);
  return out;
}

}  // namespace vge::eval

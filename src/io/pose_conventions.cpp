#include "io/pose_conventions.h"

namespace vge::io {

WorldToCamera to_world_to_camera(const CameraToWorld& pose) { return WorldToCamera{pose.T.inverse()}; }

CameraToWorld to_camera_to_world(const WorldToCamera& extrinsics) { return CameraToWorld{extrinsics.T.inverse()}; }

Eigen::Quaterniond quat_from_xyzw(double x, double y, double z, double w) {
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

Eigen::Quaterniond quat_from_wxyz(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

namespace {
// q and -q are the same rotation; one sign makes written files reproducible.
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  return n.w() < 0 ? Eigen::Quaterniond(-n.w(), -n.x(), -n.y(), -n.z()) : n;
}
}  // namespace

std::array<double, 4> quat_to_xyzw(const Eigen::Quaterniond& q) {
  const auto c = canonical(q);
  return {c.x(), c.y(), c.z(), c.w()};
}

std::array<double, 4> quat_to_wxyz(const Eigen::Quaterniond& q) {
  const auto c = canonical(q);
  return {c.w(), c.x(), c.y(), c.z()};
}

CameraToWorld pose_from_tum(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  CameraToWorld p;
  p.T.linear() = q.normalized().toRotationMatrix();
  p.T.translation() = t;
  return p;
}

WorldToCamera extrinsics_from_colmap(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  WorldToCamera e;
  e.T.linear() = q.normalized().toRotationMatrix();
  e.T.translation() = t;
  return e;
}

WorldToCamera extrinsics_from_3x4(const Eigen::Matrix<double, 3, 4>& Rt) {
  WorldToCamera e;
  e.T.linear() = Rt.leftCols<3>();
  e.T.translation() = Rt.col(3);
  return e;
}

}  // namespace vge::io

#pragma once
// THE one place where vggt-edge writes down its pose conventions, and the only
// place that converts between them. Every reader and writer goes through these
// types and functions, so a convention bug can only live here.
//
// Camera axes: OpenCV everywhere -- x right, y down, z forward (looking along +z).
// VGGT, COLMAP, ETH3D and the TUM ground truth used here all share these axes, so
// no axis flip happens anywhere in vggt-edge.
//
// Two directions of the same rigid transform, kept as distinct types so that one
// cannot be passed where the other is meant:
//
//   CameraToWorld  (T_wc, "camera pose")     X_world = R * X_cam + t
//       t is the camera centre in world coordinates, R's columns are the camera
//       axes in world coordinates.
//       Files: TUM / ETH3D-SLAM groundtruth.txt and every TUM trajectory we write
//       ("timestamp tx ty tz qx qy qz qw"). Metrics: ATE, RPE, plots and coverage
//       work on camera centres and camera-to-world rotations.
//
//   WorldToCamera  (T_cw, "extrinsics")      X_cam = R * X_world + t
//       The camera centre is -R^T t.
//       Files: COLMAP images.txt ("IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME").
//       VGGT's predicted extrinsics ([R|t], 3x4) and its pose-AUC evaluation
//       (relative pose of frames i, j = T_cw,i * T_cw,j^-1) use this direction.
//
// Quaternions are Hamilton unit quaternions of R in both files; only the order of
// the four numbers differs:
//   TUM:    qx qy qz qw   (scalar last)   -> quat_from_xyzw / quat_to_xyzw
//   COLMAP: qw qx qy qz   (scalar first)  -> quat_from_wxyz / quat_to_wxyz
// Eigen::Quaterniond(w, x, y, z) takes scalar first but stores coeffs() as
// (x, y, z, w); never hand coeffs() to a file, use the functions below. Readers
// normalise quaternions; writers emit the sign with qw >= 0.
//
// Intrinsics: pinhole fx fy cx cy in pixels, exactly as calibration.txt (ETH3D /
// TUM) and COLMAP's PINHOLE model list them; they are passed through unchanged
// (no half-pixel shift is applied anywhere).
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vge::io {

struct CameraToWorld {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Vector3d centre() const { return T.translation(); }
  Eigen::Matrix3d rotation() const { return T.linear(); }
};

struct WorldToCamera {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Vector3d centre() const { return -(T.linear().transpose() * T.translation()); }
};

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// --- direction of the transform ---
WorldToCamera to_world_to_camera(const CameraToWorld& pose);
CameraToWorld to_camera_to_world(const WorldToCamera& extrinsics);

// --- quaternion order in files (inputs need not be normalised, but must not be ~0) ---
Eigen::Quaterniond quat_from_xyzw(double x, double y, double z, double w);  // TUM
Eigen::Quaterniond quat_from_wxyz(double w, double x, double y, double z);  // COLMAP
std::array<double, 4> quat_to_xyzw(const Eigen::Quaterniond& q);            // TUM, qw >= 0
std::array<double, 4> quat_to_wxyz(const Eigen::Quaterniond& q);            // COLMAP, qw >= 0
// Readers reject quaternions whose norm is below this (a zero or garbage row).
constexpr double kMinQuaternionNorm = 1e-6;

// --- whole poses as the files store them ---
CameraToWorld pose_from_tum(const Eigen::Vector3d& t, const Eigen::Quaterniond& q);
WorldToCamera extrinsics_from_colmap(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);
// VGGT's extrinsic output: a 3x4 [R|t] world-to-camera matrix in OpenCV axes.
WorldToCamera extrinsics_from_3x4(const Eigen::Matrix<double, 3, 4>& Rt);

}  // namespace vge::io

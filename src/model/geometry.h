#pragma once
// vggt/utils/pose_enc.py, rotation.py and geometry.py on the host (Eigen, double):
// pose encodings ↔ extrinsics/intrinsics, and depth-map unprojection.
// Conventions (as the official code): extrinsic = camera-from-world [R | t], OpenCV
// axes (x right, y down, z forward); quaternion x, y, z, w (scalar last); principal
// point exactly (W/2, H/2); pixel (u, v) = (column, row) index, no +0.5.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace vge::model {

struct Camera {
  Eigen::Matrix<double, 3, 4> extrinsic;  // camera-from-world
  Eigen::Matrix3d intrinsic;
};

// One 9-value encoding [t(3), quat xyzw(4), fov_h, fov_w] → camera for an H×W image.
// The quaternion need not be normalised (quat_to_mat divides by its squared norm).
Camera pose_encoding_to_camera(const float* enc9, int64_t H, int64_t W);
std::vector<Camera> pose_encoding_to_cameras(const std::vector<float>& enc, int64_t H, int64_t W);

// Inverse: camera → 9 values (quaternion standardised to w >= 0, fov from fy, fx).
std::array<double, 9> camera_to_pose_encoding(const Camera& cam, int64_t H, int64_t W);

// unproject_depth_map_to_point_map: depth [H*W] of one frame → world points [H*W*3].
std::vector<double> unproject_depth(const float* depth, int64_t H, int64_t W, const Camera& cam);

}  // namespace vge::model

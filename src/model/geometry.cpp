#include "model/geometry.h"

#include <Eigen/Geometry>
#include <cmath>

#include "vggt_edge/error.h"

namespace vge::model {

Camera pose_encoding_to_camera(const float* e, int64_t H, int64_t W) {
  const double x = e[3], y = e[4], z = e[5], w = e[6];
  const double two_s = 2.0 / (x * x + y * y + z * z + w * w);  // quat_to_mat: no prior normalisation
  Eigen::Matrix3d R;
  R << 1 - two_s * (y * y + z * z), two_s * (x * y - z * w), two_s * (x * z + y * w),
       two_s * (x * y + z * w), 1 - two_s * (x * x + z * z), two_s * (y * z - x * w),
       two_s * (x * z - y * w), two_s * (y * z + x * w), 1 - two_s * (x * x + y * y);
  Camera c;
  c.extrinsic.leftCols<3>() = R;
  c.extrinsic.col(3) = Eigen::Vector3d(e[0], e[1], e[2]);
  const double fy = (double(H) / 2.0) / std::tan(double(e[7]) / 2.0);
  const double fx = (double(W) / 2.0) / std::tan(double(e[8]) / 2.0);
  c.intrinsic << fx, 0, double(W) / 2.0, 0, fy, double(H) / 2.0, 0, 0, 1;
  return c;
}

std::vector<Camera> pose_encoding_to_cameras(const std::vector<float>& enc, int64_t H, int64_t W) {
  if (enc.size() % 9) throw Error("pose encodings have 9 values per frame, got " + std::to_string(enc.size()));
  std::vector<Camera> cams;
  for (size_t i = 0; i < enc.size(); i += 9) cams.push_back(pose_encoding_to_camera(enc.data() + i, H, W));
  return cams;
}

std::array<double, 9> camera_to_pose_encoding(const Camera& cam, int64_t H, int64_t W) {
  Eigen::Quaterniond q(Eigen::Matrix3d(cam.extrinsic.leftCols<3>()));
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // standardize_quaternion: non-negative real part
  const double fov_h = 2.0 * std::atan((double(H) / 2.0) / cam.intrinsic(1, 1));
  const double fov_w = 2.0 * std::atan((double(W) / 2.0) / cam.intrinsic(0, 0));
  const auto t = cam.extrinsic.col(3);
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), fov_h, fov_w};
}

std::vector<double> unproject_depth(const float* depth, int64_t H, int64_t W, const Camera& cam) {
  const Eigen::Matrix3d R = cam.extrinsic.leftCols<3>();
  const Eigen::Vector3d t = cam.extrinsic.col(3);
  // closed_form_inverse_se3: world-from-camera = [Rᵀ | -Rᵀ t].
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d tw = -Rt * t;
  const double fu = cam.intrinsic(0, 0), fv = cam.intrinsic(1, 1), cu = cam.intrinsic(0, 2), cv = cam.intrinsic(1, 2);
  std::vector<double> out(H * W * 3);
  for (int64_t v = 0; v < H; ++v)
    for (int64_t u = 0; u < W; ++u) {
      const double d = depth[v * W + u];
      const Eigen::Vector3d pc((double(u) - cu) * d / fu, (double(v) - cv) * d / fv, d);
      const Eigen::Vector3d pw = Rt * pc + tw;
      for (int k = 0; k < 3; ++k) out[(v * W + u) * 3 + k] = pw[k];
    }
  return out;
}

}  // namespace vge::model

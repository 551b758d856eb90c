#pragma once
// A scene whose model outputs are known exactly, for the COLMAP export tests: a sphere in
// front of a wall, seen by three cameras side by side. The "model outputs" are what a
// perfect VGGT would predict: depth by ray casting, cameras as pose encodings (so
// frame_geometry builds the frames exactly as reconstruct does), and images at half the
// original resolution (original 112x84 -> model 56x42), so original and model pixels differ.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "model/geometry.h"
#include "model/vggt.h"
#include "pipeline/frame_geometry.h"

namespace vge::test {

struct SyntheticScene {
  model::VggtOutputs out;
  io::ImageBatch batch;
  std::vector<pipeline::FrameGeometry> frames;
};

inline const Eigen::Vector3d kSphereCentre(0.1, 0.05, 2.2);
constexpr double kSphereRadius = 0.45;
constexpr double kWallZ = 3.0;

// Depth along the camera's z of the first surface the ray through (u, v) meets.
inline double cast_ray(const model::Camera& cam, double u, double v) {
  const Eigen::Matrix3d R = cam.extrinsic.leftCols<3>();
  const Eigen::Vector3d C = -R.transpose() * cam.extrinsic.col(3);
  const Eigen::Vector3d d = R.transpose() * (cam.intrinsic.inverse() * Eigen::Vector3d(u, v, 1));  // z-depth 1
  double t = (kWallZ - C.z()) / d.z();
  const Eigen::Vector3d oc = C - kSphereCentre;
  const double a = d.squaredNorm(), b = 2 * oc.dot(d), c = oc.squaredNorm() - kSphereRadius * kSphereRadius;
  const double disc = b * b - 4 * a * c;
  if (disc >= 0) {
    const double near = (-b - std::sqrt(disc)) / (2 * a);
    if (near > 0 && near < t) t = near;
  }
  return t;
}

// focal_step: frame s's focal length is 48 * (1 + focal_step * (s - 1)) model pixels (VGGT's
// per-frame intrinsics differ a little).
inline SyntheticScene synthetic_scene(int S = 3, double focal_step = 0) {
  const int64_t H = 42, W = 56;
  SyntheticScene sc;
  sc.out.S = S;
  sc.out.H = H;
  sc.out.W = W;
  sc.batch.S = S;
  sc.batch.H = int(H);
  sc.batch.W = int(W);
  std::vector<pipeline::ChosenFrame> chosen;
  for (int s = 0; s < S; ++s) {
    model::Camera cam;
    const double f = 48 * (1 + focal_step * (s - 1));
    cam.intrinsic << f, 0, W / 2.0, 0, f, H / 2.0, 0, 0, 1;
    // Side by side, each turned a little towards the sphere.
    const Eigen::Vector3d centre(-0.25 + 0.25 * s, 0.04 * s, 0.0);
    const Eigen::Matrix3d R_c2w = Eigen::AngleAxisd(-0.08 * (s - 1), Eigen::Vector3d::UnitY()).toRotationMatrix();
    cam.extrinsic.leftCols<3>() = R_c2w.transpose();
    cam.extrinsic.col(3) = -R_c2w.transpose() * centre;
    const auto enc = model::camera_to_pose_encoding(cam, H, W);
    for (double e : enc) sc.out.pose_enc.push_back(float(e));
    for (int64_t y = 0; y < H; ++y)
      for (int64_t x = 0; x < W; ++x) {
        sc.out.depth.push_back(float(cast_ray(cam, double(x), double(y))));
        sc.out.depth_conf.push_back(2.0f + float((x + y + s) % 5));
      }
    for (int k = 0; k < 3; ++k)
      for (int64_t p = 0; p < H * W; ++p) sc.batch.images.push_back(float((p * (k + 1) + s * 17) % 256) / 255.0f);
    io::ImageTransform t;
    t.original_width = 112;
    t.original_height = 84;
    t.resized_width = int(W);
    t.resized_height = int(H);
    t.scale_x = t.scale_y = 0.5;
    sc.batch.transforms.push_back(t);
    chosen.push_back({s, "f" + std::to_string(s), {}, "frame_" + std::to_string(s) + ".png", std::nullopt});
  }
  sc.frames = pipeline::frame_geometry(sc.out, sc.batch, chosen);
  return sc;
}

}  // namespace vge::test

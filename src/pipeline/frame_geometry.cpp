#include "pipeline/frame_geometry.h"

#include <algorithm>
#include <cmath>

#include "vggt_edge/error.h"

namespace vge::pipeline {

io::PinholeIntrinsics intrinsics_in_original_pixels(const Eigen::Matrix3d& K, const io::ImageTransform& t) {
  // Focal lengths only scale; the principal point is a pixel position.
  const io::PixelXY c = t.to_original(K(0, 2), K(1, 2));
  return {K(0, 0) / t.scale_x, K(1, 1) / t.scale_y, c.x, c.y};
}

std::vector<FrameGeometry> frame_geometry(const model::VggtOutputs& out, const io::ImageBatch& batch,
                                          const std::vector<ChosenFrame>& frames) {
  if (out.pose_enc.size() != size_t(out.S) * 9)
    throw Error("the camera head's output is missing (--heads must include camera)");
  if (size_t(out.S) != frames.size() || batch.transforms.size() != frames.size())
    throw Error("internal: " + std::to_string(out.S) + " model frames for " + std::to_string(frames.size()) + " chosen");
  const auto cams = model::pose_encoding_to_cameras(out.pose_enc, out.H, out.W);
  std::vector<FrameGeometry> g(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    g[i].index = frames[i].index;
    g[i].export_name = frames[i].export_name;
    g[i].timestamp = frames[i].timestamp;
    g[i].transform = batch.transforms[i];
    g[i].model_camera = cams[i];
    g[i].intrinsics = intrinsics_in_original_pixels(cams[i].intrinsic, batch.transforms[i]);
    g[i].pose = io::to_camera_to_world(io::extrinsics_from_3x4(cams[i].extrinsic));
  }
  return g;
}

PixelRect content_rect(const io::ImageTransform& t, int64_t H, int64_t W) {
  // The original image's corners in model pixels: [offset, offset + resized) (a negative
  // offset is the part crop mode cut off), clamped to the model image.
  auto clamp = [](double v, int64_t hi) { return std::clamp<int64_t>(int64_t(std::lround(v)), 0, hi); };
  const io::PixelXY a = t.to_model(0, 0), b = t.to_model(t.original_width, t.original_height);
  return {clamp(a.x, W), clamp(a.y, H), clamp(b.x, W), clamp(b.y, H)};
}

}  // namespace vge::pipeline

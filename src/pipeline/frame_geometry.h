#pragma once
// The model's cameras, per chosen frame, in the coordinates users work in: the
// intrinsics mapped from the model's H x W input back to the original image's pixels
// through the preprocessing transform (io/preprocess.h ImageTransform), the pose as
// camera-to-world (io/pose_conventions.h). Pixels map back with
// ImageTransform::to_original (x_orig = (x_model - offset) / scale, no half-pixel
// shift), the convention every vggt-edge reader and writer shares.
#include <optional>
#include <string>
#include <vector>

#include "io/pose_conventions.h"
#include "io/preprocess.h"
#include "model/geometry.h"
#include "model/vggt.h"
#include "pipeline/frame_choice.h"

namespace vge::pipeline {

struct FrameGeometry {
  int64_t index = 0;                // among the frames read
  std::string export_name;
  std::optional<double> timestamp;
  io::ImageTransform transform;     // original -> model pixels
  model::Camera model_camera;       // at the model resolution (what unprojection uses)
  io::PinholeIntrinsics intrinsics; // original pixels
  io::CameraToWorld pose;
};

// K (model pixels) -> fx fy cx cy of the original image.
io::PinholeIntrinsics intrinsics_in_original_pixels(const Eigen::Matrix3d& K, const io::ImageTransform& t);

// Needs the camera head's pose_enc; one entry per frame, in batch order.
std::vector<FrameGeometry> frame_geometry(const model::VggtOutputs& out, const io::ImageBatch& batch,
                                          const std::vector<ChosenFrame>& frames);

// The model pixels that show the image (not the white padding of pad mode or of mixed
// sizes): [x0, x1) x [y0, y1).
struct PixelRect {
  int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(int64_t x, int64_t y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};
PixelRect content_rect(const io::ImageTransform& t, int64_t H, int64_t W);

}  // namespace vge::pipeline

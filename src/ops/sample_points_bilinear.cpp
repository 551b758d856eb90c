#include "ops/sample_points_bilinear.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;

// grid_sample(align_corners=True) unnormalises bilinear_sampler's coordinates by (size-1)/max(size-1, 1).
float unnormalise(int64_t size) { return size > 1 ? 1.f : 0.f; }
}  // namespace

void sample_points_bilinear(Recorder& rec, const TensorView& map, int64_t frames, const TensorView& points,
                            Padding padding, const TensorView& out) {
  require_nhwc(map, "sample_points_bilinear", "map");
  require_f32(points, "sample_points_bilinear", "points");
  require_f32(out, "sample_points_bilinear", "out");
  const int64_t H = map.shape[1], W = map.shape[2], C = map.shape[3];
  require(frames >= 1 && frames <= map.shape[0], "sample_points_bilinear",
          "frames must be in [1, " + std::to_string(map.shape[0]) + "], got " + std::to_string(frames));
  require(points.shape.size() == 2 && points.shape[1] == 2, "sample_points_bilinear",
          "points must be [P, 2], got " + shape_string(points.shape));
  const int64_t P = points.shape[0];
  require(out.shape == Shape({P, C}), "sample_points_bilinear",
          "out must be " + shape_string({P, C}) + ", got " + shape_string(out.shape));
  if (P == 0 || C == 0) return;
  require(H > 0 && W > 0, "sample_points_bilinear", "empty map");
  require_u32(out.numel(), "sample_points_bilinear");
  Context& ctx = rec.ctx();
  // Only frames [0, frames) are read (the tracker samples frame 0): bind just those.
  const TensorView read = map.rows(0, frames);
  row_chunks(ctx, "sample_points_bilinear", 1, {whole("map", read), whole("points", points), whole("out", out)});
  SamplePointsPush p{uint32_t(P), uint32_t(frames), uint32_t(H), uint32_t(W), uint32_t(C),
                     padding == Padding::Border ? 1u : 0u, unnormalise(W), unnormalise(H)};
  rec.dispatch(storage_kernel(ctx, "sample_points_bilinear", 3, sizeof p, kLocal), {read.span, points.span, out.span}, p,
               {grid_groups(ctx, out.numel(), kLocal)},
               {"sample_points", std::to_string(P) + "x" + shape_string(map.shape), 8.0 * out.numel(),
                20.0 * out.numel()});
}

}  // namespace vge::ops

#include "ops/corr_sample.h"

#include <cmath>

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

void corr_sample(Recorder& rec, const TensorView& fmap, const TensorView& feats, const TensorView& coords,
                 float level_scale, int64_t radius, const TensorView& out, int64_t out_offset) {
  require_nhwc(fmap, "corr_sample", "fmap");
  require_f32(feats, "corr_sample", "feats");
  require_f32(coords, "corr_sample", "coords");
  require_f32(out, "corr_sample", "out");
  const int64_t S = fmap.shape[0], H = fmap.shape[1], W = fmap.shape[2], C = fmap.shape[3];
  require(radius >= 0 && radius <= 5, "corr_sample", "radius must be in [0, 5], got " + std::to_string(radius));
  require(H >= 1 && W >= 1, "corr_sample", "empty pyramid level " + std::to_string(H) + "x" + std::to_string(W));
  require(feats.shape.size() == 2 && feats.shape[1] == C, "corr_sample",
          "feats must be [P, " + std::to_string(C) + "], got " + shape_string(feats.shape));
  const int64_t P = feats.shape[0], side = 2 * radius + 1;
  require(P % S == 0, "corr_sample", "points (" + std::to_string(P) + ") must be tracks × " + std::to_string(S) + " frames");
  require(coords.shape == Shape({P, 2}), "corr_sample",
          "coords must be " + shape_string({P, 2}) + ", got " + shape_string(coords.shape));
  require(out.shape.size() == 2 && out.shape[0] == P && out_offset >= 0 && out_offset + side * side <= out.shape[1],
          "corr_sample",
          "out " + shape_string(out.shape) + " has no room for " + std::to_string(side * side) + " values at column " +
              std::to_string(out_offset));
  if (P == 0) return;
  require_u32(out.numel(), "corr_sample");
  require_u32(feats.numel(), "corr_sample");
  Context& ctx = rec.ctx();
  // The pyramid is split by frames; every dispatch walks all points and handles those of its frames.
  const double window = double(side + 1) * double(side + 1);
  const Kernel& k = storage_kernel(ctx, "corr_sample", 4, sizeof(CorrSamplePush), kLocal);
  for (const RowChunk& c : row_chunks(ctx, "corr_sample", S,
                                      {rows_of("fmap", fmap.reshaped({S, H * W * C})), whole("feats", feats),
                                       whole("coords", coords), whole("out", out)})) {
    CorrSamplePush p{uint32_t(P), uint32_t(S), uint32_t(H), uint32_t(W), uint32_t(C), uint32_t(radius),
                     uint32_t(out.shape[1]), uint32_t(out_offset), level_scale, 1.f / std::sqrt(float(C)),
                     uint32_t(c[0].first), uint32_t(c.first_row), uint32_t(c.rows)};
    const double points = double(P) * double(c.rows) / double(S);
    rec.dispatch(k, {c[0].span, c[1].span, c[2].span, c[3].span}, p, {grid_groups(ctx, P, kLocal)},
                 {"corr_sample", std::to_string(P) + "x" + shape_string(fmap.shape) + " r" + std::to_string(radius),
                  2.0 * points * window * C, 4.0 * points * window * 2 * C});
  }
}

}  // namespace vge::ops

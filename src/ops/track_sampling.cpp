#include "ops/track_sampling.h"

#include <cmath>

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;

const Kernel& storage_kernel(Context& ctx, const char* shader, size_t bindings, uint32_t push_size) {
  return ctx.kernel({shader, std::vector<BindingKind>(bindings, BindingKind::Storage), push_size, {kLocal}});
}

void require_nhwc(const TensorView& t, const char* op, const char* name) {
  require_f32(t, op, name);
  require(t.shape.size() == 4, op, std::string(name) + " must be NHWC [F, H, W, C], got " + shape_string(t.shape));
}

void require_u32(int64_t v, const char* op) {
  require(v >= 0 && v < (int64_t(1) << 32), op, "index range beyond 32 bits");
}

// grid_sample(align_corners=True) unnormalises bilinear_sampler's coordinates by (size-1)/max(size-1, 1).
float unnormalise(int64_t size) { return size > 1 ? 1.f : 0.f; }
}  // namespace

void avg_pool2x2_nhwc(Recorder& rec, const TensorView& x, const TensorView& y) {
  require_nhwc(x, "avg_pool2x2_nhwc", "x");
  require_nhwc(y, "avg_pool2x2_nhwc", "y");
  const int64_t F = x.shape[0], H = x.shape[1], W = x.shape[2], C = x.shape[3];
  const Shape want{F, H / 2, W / 2, C};
  require(y.shape == want, "avg_pool2x2_nhwc", "y must be " + shape_string(want) + ", got " + shape_string(y.shape));
  if (y.numel() == 0) return;
  Context& ctx = rec.ctx();
  const Kernel& k = storage_kernel(ctx, "avg_pool2x2_nhwc", 2, sizeof(AvgPoolPush));
  for (const RowChunk& c : row_chunks(ctx, "avg_pool2x2_nhwc", F,
                                      {rows_of("x", x.reshaped({F, H * W * C})),
                                       rows_of("y", y.reshaped({F, (H / 2) * (W / 2) * C}))})) {
    AvgPoolPush p{uint32_t(c.rows), uint32_t(H), uint32_t(W), uint32_t(C), uint32_t(c[0].first), uint32_t(c[1].first)};
    const double n = double(c.rows) * (H / 2) * (W / 2) * C;
    rec.dispatch(k, {c[0].span, c[1].span}, p, {grid_groups(ctx, uint64_t(n), kLocal)},
                 {"avg_pool2x2", shape_string(x.shape), 4.0 * n, 4.0 * 5 * n});
  }
}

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
  rec.dispatch(storage_kernel(ctx, "sample_points_bilinear", 3, sizeof p), {read.span, points.span, out.span}, p,
               {grid_groups(ctx, out.numel(), kLocal)},
               {"sample_points", std::to_string(P) + "x" + shape_string(map.shape), 8.0 * out.numel(),
                20.0 * out.numel()});
}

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
  const Kernel& k = storage_kernel(ctx, "corr_sample", 4, sizeof(CorrSamplePush));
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

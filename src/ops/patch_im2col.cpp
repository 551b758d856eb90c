#include "ops/patch_im2col.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

void patch_im2col(Recorder& rec, const TensorView& images, int64_t ps, const std::array<float, 3>& mean,
                  const std::array<float, 3>& std, const TensorView& col) {
  require_f32(images, "patch_im2col", "images");
  require(images.shape.size() == 4 && images.shape[1] == 3, "patch_im2col",
          "images must be [F, 3, H, W], got " + shape_string(images.shape));
  const int64_t F = images.shape[0], H = images.shape[2], W = images.shape[3];
  require(ps > 0 && H % ps == 0 && W % ps == 0, "patch_im2col",
          "image size " + std::to_string(H) + "x" + std::to_string(W) + " is not a multiple of the patch size " +
              std::to_string(ps));
  const int64_t gh = H / ps, gw = W / ps, K = 3 * ps * ps;
  require(col.shape == Shape({F * gh * gw, K}), "patch_im2col",
          "col must be " + shape_string({F * gh * gw, K}) + ", got " + shape_string(col.shape));
  Context& ctx = rec.ctx();
  const Kernel& k = storage_kernel(ctx, "patch_im2col", 2, sizeof(PatchIm2colPush), kLocal);
  for (const RowChunk& c : row_chunks(ctx, "patch_im2col", F,
                                      {rows_of("images", images.reshaped({F, 3 * H * W})),
                                       rows_of("col", col.reshaped({F, gh * gw * K}))})) {
    PatchIm2colPush p{uint32_t(c.rows), uint32_t(H), uint32_t(W), uint32_t(ps), uint32_t(gh), uint32_t(gw),
                      uint32_t(c[0].first), uint32_t(c[1].first),
                      {mean[0], mean[1], mean[2], 0}, {1 / std[0], 1 / std[1], 1 / std[2], 0}};
    const int64_t n = c.rows * gh * gw * K;
    rec.dispatch(k, {c[0].span, c[1].span}, p, {grid_groups(ctx, n, kLocal)},
                 {"patch_im2col", shape_string(images.shape), 2.0 * n, 8.0 * n});
  }
}

}  // namespace vge::ops

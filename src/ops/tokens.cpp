#include "ops/tokens.h"

#include "ops/common.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;

const Kernel& simple_kernel(Context& ctx, const char* shader, size_t bindings, uint32_t push_size) {
  return ctx.kernel({shader, std::vector<BindingKind>(bindings, BindingKind::Storage), push_size, {kLocal}});
}

void require_u32(int64_t v, const char* op) {
  require(v >= 0 && v <= int64_t(UINT32_MAX), op, "index range beyond 32 bits");
}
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
  require_u32(col.numel(), "patch_im2col");
  Context& ctx = rec.ctx();
  PatchIm2colPush p{uint32_t(F), uint32_t(H), uint32_t(W), uint32_t(ps), uint32_t(gh), uint32_t(gw), 0, 0,
                    {mean[0], mean[1], mean[2], 0}, {1 / std[0], 1 / std[1], 1 / std[2], 0}};
  rec.dispatch(simple_kernel(ctx, "patch_im2col", 2, sizeof p), {images.span, col.span}, p,
               {grid_groups(ctx, col.numel(), kLocal)},
               {"patch_im2col", shape_string(images.shape), 2.0 * col.numel(), 8.0 * col.numel()});
}

void assemble_tokens(Recorder& rec, const TensorView& special, const TokenSource& src, const TensorView* pos,
                     int64_t pos_first, const TensorView& out) {
  require(out.shape.size() == 3 && special.shape.size() == 3, "assemble_tokens",
          "out must be [F, T, C] and special [sets, n, C]");
  const int64_t F = out.shape[0], T = out.shape[1], C = out.shape[2], n_special = special.shape[1];
  require(special.shape[2] == C && special.shape[0] >= 1 && n_special <= T, "assemble_tokens",
          "special " + shape_string(special.shape) + " does not fit out " + shape_string(out.shape));
  const int64_t last_src = src.first + (F - 1) * src.frame_stride + (T - n_special) * C;
  require(last_src <= src.data.numel(), "assemble_tokens", "patch rows reach past the source tensor");
  if (pos) require((pos_first + T - n_special) * C <= pos->numel(), "assemble_tokens", "pos embed too short");
  require_u32(out.numel(), "assemble_tokens");
  Context& ctx = rec.ctx();
  AssembleTokensPush p{uint32_t(F), uint32_t(T), uint32_t(n_special), uint32_t(C), uint32_t(special.shape[0]),
                       uint32_t(src.frame_stride), uint32_t(src.first), pos ? 1u : 0u, uint32_t(pos_first)};
  rec.dispatch(simple_kernel(ctx, "assemble_tokens", 4, sizeof p),
               {special.span, src.data.span, pos ? pos->span : special.span, out.span}, p,
               {grid_groups(ctx, out.numel(), kLocal)},
               {"assemble_tokens", shape_string(out.shape), 0, 12.0 * out.numel()});
}

void copy_rows(Recorder& rec, const TensorView& src, int64_t src_first, int64_t src_stride, const TensorView& dst,
               int64_t dst_first, int64_t dst_stride, int64_t rows, int64_t cols) {
  if (rows == 0 || cols == 0) return;
  require(src.dtype == dst.dtype && dtype_size(src.dtype) == 4, "copy_rows", "32-bit tensors only");
  require(src_first + (rows - 1) * src_stride + cols <= src.numel(), "copy_rows", "source range out of bounds");
  require(dst_first + (rows - 1) * dst_stride + cols <= dst.numel(), "copy_rows", "destination range out of bounds");
  require_u32(dst.numel(), "copy_rows");
  require_u32(src.numel(), "copy_rows");
  Context& ctx = rec.ctx();
  CopyRowsPush p{uint32_t(rows), uint32_t(cols), uint32_t(src_first), uint32_t(src_stride), uint32_t(dst_first),
                 uint32_t(dst_stride)};
  rec.dispatch(simple_kernel(ctx, "copy_rows", 2, sizeof p), {src.span, dst.span}, p,
               {grid_groups(ctx, rows * cols, kLocal)},
               {"copy_rows", std::to_string(rows) + "x" + std::to_string(cols), 0, 8.0 * rows * cols});
}

}  // namespace vge::ops

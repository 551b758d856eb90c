#include "ops/tokens.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;

const Kernel& simple_kernel(Context& ctx, const char* shader, size_t bindings, uint32_t push_size) {
  return ctx.kernel({shader, std::vector<BindingKind>(bindings, BindingKind::Storage), push_size, {kLocal}});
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
  Context& ctx = rec.ctx();
  const Kernel& k = simple_kernel(ctx, "patch_im2col", 2, sizeof(PatchIm2colPush));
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
  Context& ctx = rec.ctx();
  const Kernel& k = simple_kernel(ctx, "assemble_tokens", 4, sizeof(AssembleTokensPush));
  const int64_t patches = T - n_special;
  const RowOperand pos_rows = pos ? RowOperand{"pos", *pos, pos_first * C, 0, patches * C} : whole("pos", special);
  for (const RowChunk& c : row_chunks(ctx, "assemble_tokens", F,
                                      {whole("special", special),
                                       RowOperand{"src", src.data, src.first, src.frame_stride, patches * C},
                                       pos_rows, rows_of("out", out.reshaped({F, T * C}))})) {
    AssembleTokensPush p{uint32_t(c.rows), uint32_t(T), uint32_t(n_special), uint32_t(C), uint32_t(special.shape[0]),
                         uint32_t(src.frame_stride), uint32_t(c[1].first), pos ? 1u : 0u, uint32_t(c[2].first),
                         uint32_t(c[3].first), uint32_t(c.first_row)};
    const int64_t n = c.rows * T * C;
    rec.dispatch(k, {c[0].span, c[1].span, c[2].span, c[3].span}, p, {grid_groups(ctx, n, kLocal)},
                 {"assemble_tokens", shape_string(out.shape), 0, 12.0 * n});
  }
}

void copy_rows(Recorder& rec, const TensorView& src, int64_t src_first, int64_t src_stride, const TensorView& dst,
               int64_t dst_first, int64_t dst_stride, int64_t rows, int64_t cols) {
  if (rows == 0 || cols == 0) return;
  const bool f32_or_f16 = (src.dtype == DType::F32 || src.dtype == DType::F16) &&
                          (dst.dtype == DType::F32 || dst.dtype == DType::F16);
  require(f32_or_f16 && !(src.dtype == DType::F16 && dst.dtype == DType::F16), "copy_rows",
          std::string("F32 -> F32, F32 -> F16 or F16 -> F32, got ") + dtype_name(src.dtype) + " -> " + dtype_name(dst.dtype));
  require((src.dtype == DType::F32 && dst.dtype == DType::F32) || rec.ctx().caps().storage_16bit, "copy_rows",
          "fp16 tensors need 16-bit storage, which the device lacks");
  require(src_first + (rows - 1) * src_stride + cols <= src.numel(), "copy_rows", "source range out of bounds");
  require(dst_first + (rows - 1) * dst_stride + cols <= dst.numel(), "copy_rows", "destination range out of bounds");
  Context& ctx = rec.ctx();
  const char* shader = src.dtype == DType::F16 ? "copy_rows_f16_f32" : dst.dtype == DType::F16 ? "copy_rows_f32_f16" : "copy_rows";
  const Kernel& k = simple_kernel(ctx, shader, 2, sizeof(CopyRowsPush));
  for (const RowChunk& c : row_chunks(ctx, "copy_rows", rows,
                                      {RowOperand{"src", src, src_first, src_stride, cols},
                                       RowOperand{"dst", dst, dst_first, dst_stride, cols}})) {
    CopyRowsPush p{uint32_t(c.rows), uint32_t(cols), uint32_t(c[0].first), uint32_t(src_stride), uint32_t(c[1].first),
                   uint32_t(dst_stride)};
    rec.dispatch(k, {c[0].span, c[1].span}, p, {grid_groups(ctx, c.rows * cols, kLocal)},
                 {"copy_rows", std::to_string(rows) + "x" + std::to_string(cols),
                  0, double(dtype_size(src.dtype) + dtype_size(dst.dtype)) * c.rows * cols});
  }
}

}  // namespace vge::ops

#include "ops/copy_rows.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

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
  const bool f32 = src.dtype == DType::F32 && dst.dtype == DType::F32;
  const bool whole_vec4s = f32 && cols % 4 == 0 && src_stride % 4 == 0 && dst_stride % 4 == 0;
  for (const RowChunk& c : row_chunks(ctx, "copy_rows", rows,
                                      {RowOperand{"src", src, src_first, src_stride, cols},
                                       RowOperand{"dst", dst, dst_first, dst_stride, cols}})) {
    // fp32 rows of whole vec4s on both sides are copied as vec4s (shaders/copy_rows.comp).
    const bool vec4 = whole_vec4s && c[0].first % 4 == 0 && c[1].first % 4 == 0;
    const uint32_t q = vec4 ? 4 : 1;
    const Kernel& k = storage_kernel(ctx, vec4 ? "copy_rows_v4" : shader, 2, sizeof(CopyRowsPush), kLocal);
    CopyRowsPush p{uint32_t(c.rows), uint32_t(cols / q), uint32_t(c[0].first / q), uint32_t(src_stride / q),
                   uint32_t(c[1].first / q), uint32_t(dst_stride / q)};
    rec.dispatch(k, {c[0].span, c[1].span}, p, {grid_groups(ctx, c.rows * cols / q, kLocal)},
                 {"copy_rows", std::to_string(rows) + "x" + std::to_string(cols),
                  0, double(dtype_size(src.dtype) + dtype_size(dst.dtype)) * c.rows * cols});
  }
}

}  // namespace vge::ops

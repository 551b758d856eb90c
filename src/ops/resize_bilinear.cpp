#include "ops/resize_bilinear.h"

#include "ops/common.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

void resize_bilinear(Recorder& rec, const TensorView& x, const TensorView& y) {
  require_nhwc(x, "resize_bilinear", "x");
  require_nhwc(y, "resize_bilinear", "y");
  const int64_t F = x.shape[0], IH = x.shape[1], IW = x.shape[2], C = x.shape[3], OH = y.shape[1], OW = y.shape[2];
  require(y.shape[0] == F && y.shape[3] == C, "resize_bilinear", "batch and channels must match");
  require(IH > 0 && IW > 0, "resize_bilinear", "empty input");
  if (y.numel() == 0) return;
  Context& ctx = rec.ctx();
  // area_pixel_compute_scale with align_corners=True: (in - 1) / (out - 1), 0 for a single output.
  const float sy = OH > 1 ? float(IH - 1) / float(OH - 1) : 0.f, sx = OW > 1 ? float(IW - 1) / float(OW - 1) : 0.f;
  // The input is read whole: a texel view where it fits maxTexelBufferElements, else a storage
  // buffer (row_chunks refuses an input larger than maxStorageBufferRange by name).
  // C % 4 == 0 (every resize of the model) moves vec4s: RGBA32F texels, 4 channels per access; y
  // must then start on a vec4 (a view at an odd offset takes the float kernel).
  const bool vec4 = C % 4 == 0 && y.span.offset % 16 == 0;
  const VkFormat texel = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  const uint32_t q = vec4 ? 4 : 1;
  const bool storage_reads = x.numel() > binding_limit_elements(ctx, DType::F32, texel);  // row_chunks' limit
  const Kernel& k = ctx.kernel({std::string(vec4 ? "resize_bilinear_v4" : "resize_bilinear") + reads_suffix(storage_reads),
                                {read_binding(storage_reads), BindingKind::Storage}, sizeof(ResizePush), {kLocal}});
  require(uint64_t(y.numel()) < (1ull << 32), "resize_bilinear", "output beyond 32-bit indexing");
  // The output is written in chunks of whole pixels that fit a storage binding (a 518² frame
  // with 128 channels is already 137 MB); the input is read whole through a texel buffer.
  const int64_t total = F * OH * OW;
  for (const RowChunk& c : row_chunks(ctx, "resize_bilinear", total,
                                      {whole("x", x, storage_reads ? VK_FORMAT_UNDEFINED : texel),
                                       rows_of("y", y.reshaped({total, C}))})) {
    // Whole pixels of C % 4 == 0 channels from a vec4-aligned y: every chunk starts on a vec4.
    ResizePush p{uint32_t(F), uint32_t(IH), uint32_t(IW), uint32_t(OH), uint32_t(OW), uint32_t(C / q), sy, sx,
                 uint32_t(c.first_row), uint32_t(c.rows), uint32_t(c[1].first / q)};
    rec.dispatch(k, {Binding(c[0].span, texel), c[1].span}, p, {grid_groups(ctx, c.rows, kLocal)},
                 {"resize_bilinear", shape_string(x.shape) + "->" + shape_string(y.shape), 10.0 * c.rows * C,
                  20.0 * c.rows * C});
  }
}

}  // namespace vge::ops

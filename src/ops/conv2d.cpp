#include "ops/conv2d.h"

#include "ops/common.h"
#include "ops/copy_rows.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
// im2col columns per chunk: bounded scratch even for full-resolution 3×3 convs.
constexpr uint64_t kColumnBytes = 32ull << 20;
}  // namespace

std::vector<float> conv_weight_to_gemm(const std::vector<float>& w, int64_t OC, int64_t C, int64_t KH, int64_t KW) {
  std::vector<float> out(w.size());
  for (int64_t o = 0; o < OC; ++o)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t ky = 0; ky < KH; ++ky)
        for (int64_t kx = 0; kx < KW; ++kx)
          out[o * KH * KW * C + (ky * KW + kx) * C + c] = w[((o * C + c) * KH + ky) * KW + kx];
  return out;
}

namespace {

// im2col + GEMM over x [F, H, W, C] → y [F, OH, OW, OC] (OH and OW from y), with `pad_top` zero rows
// above x (s.pad, except for a band of a frame's rows: rows above it are the frame's, not padding)
// and zero rows below where y's rows reach past x's.
void im2col_linear(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias,
                   const Conv2dShape& s, int64_t pad_top, const TensorView& y, Activation act) {
  Context& ctx = rec.ctx();
  const int64_t F = x.shape[0], H = x.shape[1], W = x.shape[2], C = x.shape[3];
  const int64_t OH = y.shape[1], OW = y.shape[2], OC = y.shape[3], K = weight.K, rows = F * OH * OW;
  if (y.span.offset % ctx.caps().min_storage_buffer_offset_alignment != 0) {
    // A frame or band of y not on an offset the GEMM can bind (it takes none): computed aside, copied in.
    Tensor aside(ctx, y.shape, DType::F32, "conv2d.y_aside");
    im2col_linear(rec, x, weight, bias, s, pad_top, aside, act);
    copy_rows(rec, aside, 0, OC, y, 0, OC, rows, OC);
    rec.hold(std::move(aside));
    return;
  }
  // im2col reads x whole through a texel buffer: frames go in chunks that fit one (a DPT head's
  // full-resolution map is 137 MB per 518² frame, 8 frames 1.1 GB). Where one frame is larger
  // than a texel view (maxTexelBufferElements), through a storage buffer, chunked to fit that.
  // C % 4 == 0 (every conv of the model) copies vec4s: x read as RGBA32F texels.
  const bool vec4 = C % 4 == 0;
  const VkFormat texel = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  // (A frame's binding starts on an aligned texel at or before it: the limit row_chunks applies.)
  const bool storage_reads = H * W * C > binding_limit_elements(ctx, DType::F32, texel);
  const VkFormat xfmt = storage_reads ? VK_FORMAT_UNDEFINED : texel;
  const auto frames = row_chunks(ctx, "conv2d", F, {rows_of("x", x.reshaped({F, H * W * C}), xfmt)});
  if (frames.size() > 1) {
    for (const RowChunk& c : frames)
      im2col_linear(rec, x.rows(c.first_row, c.rows), weight, bias, s, pad_top, y.rows(c.first_row, c.rows), act);
    return;
  }
  // Column rows per chunk: 32 MiB or one binding, whichever is less, in a multiple of the rows that
  // keep each chunk's y on 256 bytes (64 rows, fewer for wide rows) — the GEMM binds y from there.
  const int64_t col_floats = std::min<int64_t>(kColumnBytes / 4, binding_limit_elements(ctx, DType::F32, VK_FORMAT_UNDEFINED));
  const int64_t y_rows_to_256 = rows_to_256_bytes(uint64_t(OC) * 4);
  int64_t chunk = col_floats / K;
  if (chunk < rows) {
    require(chunk >= y_rows_to_256, "conv2d",
            "a binding of " + format_bytes(uint64_t(col_floats) * 4) + " holds " + std::to_string(chunk) +
                " im2col rows of K=" + std::to_string(K) + ", fewer than the " + std::to_string(y_rows_to_256) +
                " that keep the output's chunks aligned");
    chunk -= chunk % (chunk >= 64 ? 64 : y_rows_to_256);
  }
  chunk = std::min(chunk, rows);
  const Kernel& k = ctx.kernel({std::string(vec4 ? "conv2d_v4" : "conv2d") + reads_suffix(storage_reads),
                                {read_binding(storage_reads), BindingKind::Storage}, sizeof(Im2colPush), {kLocal}});
  const TensorView y2 = y.reshaped({rows, OC});
  // One column buffer serves every chunk: the recorder's barrier between consecutive
  // dispatches orders chunk i's GEMM read before chunk i+1's im2col write.
  Tensor col(ctx, {chunk, K}, DType::F32, "conv2d.im2col");
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    const int64_t n = std::min(chunk, rows - r0);
    const TensorView cv = col.view().rows(0, n);
    const BoundOperand& xb = frames.front()[0];  // a band starts anywhere in its frame: bound aligned, + first
    Im2colPush p{uint32_t(n),    uint32_t(r0),       uint32_t(H),     uint32_t(W),       uint32_t(C),
                 uint32_t(OH),   uint32_t(OW),       uint32_t(s.kh),  uint32_t(s.kw),    uint32_t(s.stride),
                 uint32_t(s.pad), uint32_t(pad_top), uint32_t(xb.first / (vec4 ? 4 : 1))};
    rec.dispatch(k, {Binding(xb.span, texel), cv.span}, p, {grid_groups(ctx, n * s.kh * s.kw, kLocal)},
                 {"im2col", shape_string(x.shape), 0, 8.0 * n * K});
    linear(rec, cv, weight, bias, y2.rows(r0, n), act);
  }
  rec.hold(std::move(col));
}

}  // namespace

void conv2d(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias, const Conv2dShape& s,
            const TensorView& y, Activation act) {
  require_nhwc(x, "conv2d", "x");
  require_nhwc(y, "conv2d", "y");
  const int64_t F = x.shape[0], H = x.shape[1], W = x.shape[2], C = x.shape[3];
  const int64_t OH = (H + 2 * s.pad - s.kh) / s.stride + 1, OW = (W + 2 * s.pad - s.kw) / s.stride + 1;
  const int64_t K = s.kh * s.kw * C;
  require(weight.K == K, "conv2d",
          "weight must be [OC, " + std::to_string(K) + "], got " + shape_string({weight.N, weight.K}));
  const int64_t OC = weight.N;
  require(y.shape == Shape({F, OH, OW, OC}), "conv2d",
          "y must be " + shape_string({F, OH, OW, OC}) + ", got " + shape_string(y.shape));
  const int64_t rows = F * OH * OW;
  if (rows == 0) return;
  if (s.kh == 1 && s.kw == 1 && s.stride == 1 && s.pad == 0) {  // 1×1: the NHWC tensor is the GEMM input
    linear(rec, x.reshaped({rows, C}), weight, bias, y.reshaped({rows, OC}), act);
    return;
  }
  Context& ctx = rec.ctx();
  // im2col's own texel format (R32F for C not a multiple of 4: a quarter of the RGBA32F view's floats).
  const int64_t limit = largest_binding_elements(
      ctx, DType::F32, C % 4 == 0 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT);
  if (H * W * C <= limit) return im2col_linear(rec, x, weight, bias, s, s.pad, y, act);
  // One frame larger than any binding (518² × 128 channels = 137 MB, the DPT's output_conv2 input, past
  // the 128 MiB of MoltenVK and the spec minimum): bands of output rows, each bound with the input
  // rows it reads.
  const int64_t row_floats = W * C;
  require(limit / row_floats >= s.kh, "conv2d",
          "x " + shape_string(x.shape) + ": " + std::to_string(s.kh) + " input rows of " +
              format_bytes(uint64_t(s.kh * row_floats) * 4) + " exceed one binding (" + format_bytes(uint64_t(limit) * 4) +
              ")");
  const int64_t band = (limit / row_floats - s.kh) / s.stride + 1;  // output rows whose input rows fit
  for (int64_t f = 0; f < F; ++f) {
    const TensorView xf = x.rows(f, 1).reshaped({H, row_floats}), yf = y.rows(f, 1).reshaped({OH, OW * OC});
    for (int64_t oy0 = 0; oy0 < OH; oy0 += band) {
      const int64_t oy1 = std::min(OH, oy0 + band);
      const int64_t iy0 = std::max<int64_t>(0, oy0 * s.stride - s.pad);
      const int64_t iy1 = std::min(H, (oy1 - 1) * s.stride - s.pad + s.kh);
      im2col_linear(rec, xf.rows(iy0, iy1 - iy0).reshaped({1, iy1 - iy0, W, C}), weight, bias, s,
                    s.pad + iy0 - oy0 * s.stride, yf.rows(oy0, oy1 - oy0).reshaped({1, oy1 - oy0, OW, OC}), act);
    }
  }
}

}  // namespace vge::ops

#include "ops/conv.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
// im2col columns per chunk: bounded scratch even for full-resolution 3×3 convs.
constexpr uint64_t kColumnBytes = 32ull << 20;

void require_nhwc(const TensorView& t, const char* op, const char* name) {
  require_f32(t, op, name);
  require(t.shape.size() == 4, op, std::string(name) + " must be NHWC [F, H, W, C], got " + shape_string(t.shape));
}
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

std::vector<float> conv_transpose_weight_to_gemm(const std::vector<float>& w, int64_t C, int64_t OC, int64_t k) {
  std::vector<float> out(w.size());
  for (int64_t c = 0; c < C; ++c)
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t ky = 0; ky < k; ++ky)
        for (int64_t kx = 0; kx < k; ++kx) out[((ky * k + kx) * OC + o) * C + c] = w[((c * OC + o) * k + ky) * k + kx];
  return out;
}

std::vector<float> tile_bias(const std::vector<float>& bias, int64_t times) {
  std::vector<float> out;
  for (int64_t i = 0; i < times; ++i) out.insert(out.end(), bias.begin(), bias.end());
  return out;
}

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
  // im2col reads x whole through a texel buffer: frames go in chunks that fit one (a DPT head's
  // full-resolution map is 137 MB per 518² frame, 8 frames 1.1 GB).
  const auto frames = row_chunks(ctx, "conv2d", F, {rows_of("x", x.reshaped({F, H * W * C}), VK_FORMAT_R32_SFLOAT)});
  if (frames.size() > 1) {
    for (const RowChunk& c : frames)
      conv2d(rec, x.rows(c.first_row, c.rows), weight, bias, s, y.rows(c.first_row, c.rows), act);
    return;
  }
  int64_t chunk = std::max<int64_t>(1, int64_t(kColumnBytes / 4) / K);
  if (chunk >= 64) chunk -= chunk % 64;
  chunk = std::min(chunk, rows);
  const Kernel& k = ctx.kernel({"im2col_nhwc", {BindingKind::UniformTexel, BindingKind::Storage}, sizeof(Im2colPush), {kLocal}});
  const TensorView y2 = y.reshaped({rows, OC});
  // One column buffer serves every chunk: the recorder's barrier between consecutive
  // dispatches orders chunk i's GEMM read before chunk i+1's im2col write.
  Tensor col(ctx, {chunk, K}, DType::F32, "conv2d.im2col");
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    const int64_t n = std::min(chunk, rows - r0);
    const TensorView cv = col.view().rows(0, n);
    Im2colPush p{uint32_t(n), uint32_t(r0), uint32_t(H), uint32_t(W), uint32_t(C), uint32_t(OH), uint32_t(OW),
                 uint32_t(s.kh), uint32_t(s.kw), uint32_t(s.stride), uint32_t(s.pad)};
    rec.dispatch(k, {Binding(x.span, VK_FORMAT_R32_SFLOAT), cv.span}, p, {grid_groups(ctx, n * s.kh * s.kw, kLocal)},
                 {"im2col", shape_string(x.shape), 0, 8.0 * n * K});
    linear(rec, cv, weight, bias, y2.rows(r0, n), act);
  }
  rec.hold(std::move(col));
}

void conv_transpose2d(Recorder& rec, const TensorView& x, const GemmWeight& weight, const TensorView* bias, int64_t k,
                      const TensorView& y) {
  require_nhwc(x, "conv_transpose2d", "x");
  require_nhwc(y, "conv_transpose2d", "y");
  const int64_t F = x.shape[0], h = x.shape[1], w = x.shape[2], C = x.shape[3];
  require(weight.K == C && weight.N % (k * k) == 0, "conv_transpose2d",
          "weight must be [k*k*OC, C], got " + shape_string({weight.N, weight.K}));
  const int64_t OC = weight.N / (k * k);
  require(y.shape == Shape({F, h * k, w * k, OC}), "conv_transpose2d",
          "y must be " + shape_string({F, h * k, w * k, OC}) + ", got " + shape_string(y.shape));
  if (F * h * w == 0) return;
  Context& ctx = rec.ctx();
  // Frames go in chunks so that the GEMM result and the scattered output (the same number of
  // floats) each fit one binding: 8 frames of VGGT-1B's 4× layer are 130 MiB.
  const int64_t frame_floats = h * w * k * k * OC;
  const std::vector<RowChunk> chunks =
      row_chunks(ctx, "conv_transpose2d", F,
                 {rows_of("x", x.reshaped({F, h * w * C})), rows_of("y", y.reshaped({F, frame_floats}))});
  const int64_t chunk = chunks.front().rows;
  Tensor tmp(ctx, {chunk * h * w, k * k * OC}, DType::F32, "conv_transpose2d.gemm");
  const Kernel& kern = ctx.kernel({"pixel_shuffle", {BindingKind::Storage, BindingKind::Storage}, sizeof(PixelShufflePush), {kLocal}});
  // One scratch buffer serves every chunk: the recorder's barrier between dispatches orders
  // chunk i's scatter read before chunk i+1's GEMM write.
  for (const RowChunk& c : chunks) {
    const int64_t f0 = c.first_row, n = c.rows;
    const TensorView t = tmp.view().rows(0, n * h * w);
    linear(rec, x.rows(f0, n).reshaped({n * h * w, C}), weight, bias, t);
    PixelShufflePush p{uint32_t(n), uint32_t(h), uint32_t(w), uint32_t(k), uint32_t(OC), uint32_t(c[1].first)};
    rec.dispatch(kern, {t.span, c[1].span}, p, {grid_groups(ctx, n * frame_floats, kLocal)},
                 {"pixel_shuffle", shape_string({n, h * k, w * k, OC}), 0, 8.0 * n * frame_floats});
  }
  rec.hold(std::move(tmp));
}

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
  const Kernel& k = ctx.kernel({"resize_bilinear", {BindingKind::UniformTexel, BindingKind::Storage}, sizeof(ResizePush), {kLocal}});
  require(uint64_t(y.numel()) < (1ull << 32), "resize_bilinear", "output beyond 32-bit indexing");
  // The output is written in chunks of whole pixels that fit a storage binding (a 518² frame
  // with 128 channels is already 137 MB); the input is read whole through a texel buffer.
  const int64_t total = F * OH * OW;
  for (const RowChunk& c : row_chunks(ctx, "resize_bilinear", total,
                                      {whole("x", x, VK_FORMAT_R32_SFLOAT), rows_of("y", y.reshaped({total, C}))})) {
    ResizePush p{uint32_t(F), uint32_t(IH), uint32_t(IW), uint32_t(OH), uint32_t(OW), uint32_t(C), sy, sx,
                 uint32_t(c.first_row), uint32_t(c.rows), uint32_t(c[1].first)};
    rec.dispatch(k, {Binding(c[0].span, VK_FORMAT_R32_SFLOAT), c[1].span}, p, {grid_groups(ctx, c.rows, kLocal)},
                 {"resize_bilinear", shape_string(x.shape) + "->" + shape_string(y.shape), 10.0 * c.rows * C,
                  20.0 * c.rows * C});
  }
}

}  // namespace vge::ops

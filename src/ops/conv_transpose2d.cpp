#include "ops/conv_transpose2d.h"

#include "ops/common.h"
#include "ops/row_chunks.h"

namespace vge::ops {

namespace {
constexpr uint32_t kLocal = 64;
}  // namespace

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
  auto kernel = [&](bool vec4) -> const Kernel& {
    return ctx.kernel({vec4 ? "conv_transpose2d_v4" : "conv_transpose2d", {BindingKind::Storage, BindingKind::Storage},
                       sizeof(PixelShufflePush), {kLocal}});
  };
  // One scratch buffer serves every chunk: the recorder's barrier between dispatches orders
  // chunk i's scatter read before chunk i+1's GEMM write.
  for (const RowChunk& c : chunks) {
    const int64_t f0 = c.first_row, n = c.rows;
    const TensorView t = tmp.view().rows(0, n * h * w);
    linear(rec, x.rows(f0, n).reshaped({n * h * w, C}), weight, bias, t);
    // Segments of OC % 4 == 0 values move as vec4s where the output chunk starts on one.
    const bool vec4 = OC % 4 == 0 && c[1].first % 4 == 0;
    const uint32_t q = vec4 ? 4 : 1;
    PixelShufflePush p{uint32_t(n), uint32_t(h), uint32_t(w), uint32_t(k), uint32_t(OC / q), uint32_t(c[1].first / q)};
    rec.dispatch(kernel(vec4), {t.span, c[1].span}, p, {grid_groups(ctx, n * h * w * k * k, kLocal)},
                 {"pixel_shuffle", shape_string({n, h * k, w * k, OC}), 0, 8.0 * n * frame_floats});
  }
  rec.hold(std::move(tmp));
}

}  // namespace vge::ops

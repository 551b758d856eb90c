#include "ops/gemm.h"

#include <cstdio>
#include <cstdlib>

#include "ops/common.h"

namespace vge::ops {

GemmTile gemm_tile(const Context& ctx) {
  GemmTile t;
  if (const char* env = std::getenv("VGGT_EDGE_GEMM_TILE")) {
    unsigned a = 0, b = 0;
    if (std::sscanf(env, "%ux%u", &a, &b) == 2 && a >= 1 && b >= 1 && a * b <= 64) return {a, b};
    throw Error(std::string("VGGT_EDGE_GEMM_TILE=") + env + ": expected TMxTN with TM*TN <= 64, e.g. 4x4");
  }
  (void)ctx;  // every device currently starts from the 4x4 register tile
  return t;
}

void linear(Recorder& rec, const TensorView& x, const TensorView& w, const TensorView* bias,
            const TensorView& y, Activation act) {
  require_f32(x, "linear", "x");
  require_f32(w, "linear", "weight");
  require_f32(y, "linear", "y");
  require(w.shape.size() == 2, "linear", "weight must be [N, K], got " + shape_string(w.shape));
  const int64_t N = w.shape[0], K = w.shape[1];
  require(!x.shape.empty() && x.shape.back() == K, "linear",
          "x " + shape_string(x.shape) + " does not end in K=" + std::to_string(K) + " of weight " + shape_string(w.shape));
  const int64_t M = leading_rows(x);
  require(!y.shape.empty() && y.shape.back() == N && leading_rows(y) == M, "linear",
          "y " + shape_string(y.shape) + " must be [" + std::to_string(M) + ", " + std::to_string(N) + "]");
  if (bias) {
    require_f32(*bias, "linear", "bias");
    require(bias->numel() == N, "linear", "bias must have " + std::to_string(N) + " elements");
  }
  if (M == 0 || N == 0) return;
  require(K > 0, "linear", "K must be positive");

  Context& ctx = rec.ctx();
  const auto& caps = ctx.caps();
  const bool vec4 = K % 4 == 0;
  const VkFormat fmt = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  const uint64_t texel_floats = vec4 ? 4 : 1;
  const uint64_t range_floats = caps.max_storage_buffer_range / 4;
  const uint64_t texel_limit = uint64_t(caps.max_texel_buffer_elements) * texel_floats;
  require(uint64_t(N) * K <= std::min(range_floats, texel_limit), "linear",
          "weight " + shape_string(w.shape) + " is larger than one binding; split N");

  const GemmTile tile = gemm_tile(ctx);
  const uint32_t S = subgroup_width(ctx);
  const Kernel& k = ctx.kernel({vec4 ? "gemm_f32_vec4" : "gemm_f32",
                                {BindingKind::UniformTexel, BindingKind::UniformTexel, BindingKind::Storage, BindingKind::Storage},
                                sizeof(GemmPush),
                                {S, tile.tm, tile.tn, static_cast<uint32_t>(act)},
                                S});

  // Split M so X and Y chunks fit one binding; 64-row multiples keep offsets aligned.
  const uint64_t per_row = uint64_t(std::max(K, N));
  int64_t chunk = int64_t(std::min(range_floats, texel_limit) / per_row);
  require(chunk >= 1, "linear", "one row of x or y is larger than a binding");
  chunk = std::min<int64_t>(chunk, int64_t(caps.max_workgroup_count[1]) * tile.tm);
  if (chunk >= 64) chunk -= chunk % 64;
  const TensorView x2 = x.reshaped({M, K}), y2 = y.reshaped({M, N});
  const std::string shape = std::to_string(M) + "x" + std::to_string(N) + "x" + std::to_string(K);
  for (int64_t m0 = 0; m0 < M; m0 += chunk) {
    const int64_t m = std::min(chunk, M - m0);
    GemmPush push{uint32_t(m), uint32_t(N), uint32_t(K), uint32_t(N), bias ? 1u : 0u};
    const TensorView xs = x2.rows(m0, m), ys = y2.rows(m0, m);
    rec.dispatch(k, {Binding(xs.span, fmt), Binding(w.span, fmt), bias ? bias->span : ys.span, ys.span},
                 push, {ceil_div(N, tile.tn), ceil_div(m, tile.tm)},
                 {"linear", shape, 2.0 * m * N * K, 4.0 * (double(m) * K + double(N) * K + double(m) * N)});
  }
}

}  // namespace vge::ops

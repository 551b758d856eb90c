#pragma once
// Linear layers Y = X·Wᵀ (+bias) (+GELU) in the nn.Linear layout (shaders/gemm.comp).
#include <string>

#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

enum class Activation : uint32_t { None = 0, Gelu = 1, Relu = 2 };

struct GemmPush {
  uint32_t M;
  uint32_t N;
  uint32_t K;
  uint32_t ldy;
  uint32_t has_bias;
};
static_assert(sizeof(GemmPush) <= 128);

// Register tile of one workgroup; chosen from the device (gemm_tile()) unless
// VGGT_EDGE_GEMM_TILE=TMxTN overrides it (benchmarks, experiments).
struct GemmTile {
  uint32_t tm = 4, tn = 4;
};
GemmTile gemm_tile(const Context& ctx);

// x [.., K] (leading dims flattened to M), w [N, K], bias [N] or null, y [.., N] with M rows.
void linear(Recorder& rec, const TensorView& x, const TensorView& w, const TensorView* bias,
            const TensorView& y, Activation act = Activation::None);

}  // namespace vge::ops

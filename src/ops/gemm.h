#pragma once
// Linear layers in the nn.Linear layout with fused epilogues:
//   Y = X·Ŵᵀ (+bias) (+GELU | ReLU) (then Y = R + γ ⊙ Y: residual + LayerScale, R may be Y itself)
// Ŵ in fp32, fp16, int8 or int4 (ops/gemm_weight.h), fp32 accumulation. Activations: x and y
// F32 or F16 storage in any combination, the residual in y's dtype (bias, γ F32); an F16 x needs
// fp16 uniform texel buffers (DeviceCaps::texel_f16), an F16 y storageBuffer16BitAccess, and the
// epilogue runs in fp32 with one rounding at the store. ksplit takes F32 activations only.
// Bindings: X, Y and the residual are split by rows (ops/row_chunks.h); the weight is bound whole
// (every row reads all of it) and must fit one binding: VGGT-1B's largest, 4096×1024 fp32, is 16 MiB.
// One op, four kernels, chosen per device (gemm_plan):
//   rotate   shaders/gemm_rotate.comp  register tiles, lanes split N and walk K in a lane-rotated
//                                      order (no cross-lane traffic): CPU devices (llvmpipe), K % 4 == 0
//   coopmat  shaders/gemm_coopmat.comp VK_KHR_cooperative_matrix, fp16 operands, fp32 sums: GPUs
//                                      that report a subgroup fp16×fp16+fp32 shape, K % 4 == 0, where
//                                      fp16 operands lose nothing (X F16, weights F16 or int8) or the
//                                      caller allows rounding them (VGGT_EDGE_GEMM_PRECISION=fp16; the
//                                      default fp32 keeps fp32 operands, as torch's "highest")
//   tiled    shaders/gemm_tiled.comp   shared-memory tiles: other GPUs, and K % 4 != 0
//   ksplit   shaders/gemm.comp         the first llvmpipe design (lanes split K): fp32, no residual;
//                                      only when asked for (benchmark comparisons)
// VGGT_EDGE_GEMM_KERNEL=rotate|coopmat|tiled|ksplit and VGGT_EDGE_GEMM_TILE=TMxTN override the
// choice (for coopmat the tile counts accumulator matrices per subgroup, TM*TN <= 16); the
// Context reads them once (ctx.kernel_options(), runtime/kernel_options.h).
#include <string>

#include "ops/gemm_weight.h"
#include "runtime/device_caps.h"
#include "runtime/kernel_options.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::ops {

enum class Activation : uint32_t { None = 0, Gelu = 1, Relu = 2 };

// Mirrors the push block of shaders/common/gemm_bindings.glsl (the rotate, tiled and coopmat kernels).
struct GemmPush {
  uint32_t M;
  uint32_t N;
  uint32_t K;
  uint32_t ldy;
  uint32_t ldr;         // residual row stride (floats)
  uint32_t w_words;     // 32-bit words per weight row
  uint32_t groups;      // int4: groups per row
  uint32_t group_size;  // int4: G
  uint32_t flags;       // GemmFlags
};
static_assert(sizeof(GemmPush) <= 128);

// The epilogue's steps (shaders/common/gemm_epilogue.glsl). The activation is a flag rather than a
// specialization constant, so one pipeline per weight format serves every layer.
enum GemmFlags : uint32_t {
  kGemmBias = 1, kGemmMean = 2, kGemmResidual = 4, kGemmGamma = 8, kGemmGelu = 16, kGemmRelu = 32
};

// GemmKernel and GemmTile are defined with the kernel options that can name them.
using vge::GemmKernel;
using vge::GemmTile;
const char* gemm_kernel_name(GemmKernel k);

struct GemmPlan {
  GemmKernel kernel = GemmKernel::Rotate;
  GemmTile tile;
  uint32_t lanes = 8;  // rotate, ksplit, coopmat: the subgroup size (rotate, ksplit: one subgroup per workgroup)
  CoopMatShape coopmat;  // coopmat: the device's M×N×K shape used
};
// The device's choice for a weight format, K and X's dtype (see the header comment); throws when
// an override asks for a kernel that cannot run the case.
GemmPlan gemm_plan(const Context& ctx, WeightFormat format, int64_t K, bool residual, DType x = DType::F32);

struct LinearEpilogue {
  Activation act = Activation::None;
  const TensorView* residual = nullptr;  // R [.., N] with M rows; may be y itself (in-place residual)
  const TensorView* gamma = nullptr;     // γ [N] (LayerScale); applied before the residual add

  LinearEpilogue() = default;
  LinearEpilogue(Activation a) : act(a) {}  // NOLINT: an activation alone is an epilogue
};

// x [.., K] (leading dims flattened to M), w [N, K] in any format, bias [N] or null, y [.., N];
// x, y, residual F32 or F16 as above (other combinations throw, naming the dtypes).
void linear(Recorder& rec, const TensorView& x, const GemmWeight& w, const TensorView* bias, const TensorView& y,
            const LinearEpilogue& epilogue = {});
// fp32 weight [N, K] (an nn.Linear weight as is).
inline void linear(Recorder& rec, const TensorView& x, const TensorView& w, const TensorView* bias,
                   const TensorView& y, Activation act = Activation::None) {
  linear(rec, x, GemmWeight(w), bias, y, LinearEpilogue(act));
}

}  // namespace vge::ops

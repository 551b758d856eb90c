#pragma once
// One op on random inputs for `vggt-edge profile --op NAME --shape S`: device tensors are
// made once, record() adds the op's dispatches to a recorder (the caller runs it).
// Shapes (defaults are VGGT-1B's at 518x518, one frame):
//   linear / gemm  MxNxK       Y[M,N] = X[M,K]·Wᵀ + b, fp32 weights prepared as the model's  (1374x3072x1024)
//   attention      BxNxHxD     fused QKV attention: B batches of N tokens, H heads of D       (1x1374x16x64)
//   conv           FxHxWxCxOC  3x3 conv, stride 1, pad 1, NHWC (im2col + GEMM, the DPT heads) (1x37x37x256x256)
//   layernorm      RxC         affine LayerNorm over C                                         (1374x1024)
//   softmax        RxC                                                                         (1374x1374)
//   add / gelu     N           elementwise                                                     (1406976)
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vge {
class Context;
class Recorder;
}  // namespace vge

namespace vge::profile {

struct OpWorkload {
  std::string op, shape;                     // as parsed (the shape with defaults filled in)
  std::function<void(Recorder&)> record;     // owns the tensors it binds
};

// Throws vge::Error for an unknown op or a malformed shape (the message lists the forms).
OpWorkload make_op_workload(Context& ctx, const std::string& op, const std::string& shape);

std::vector<std::string> workload_ops();

}  // namespace vge::profile

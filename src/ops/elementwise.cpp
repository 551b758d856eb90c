#include "ops/elementwise.h"

#include <numeric>

#include "ops/common.h"

namespace vge::ops {

namespace {

const char* op_name(Elementwise op) {
  switch (op) {
    case Elementwise::Add: return "add";
    case Elementwise::Mul: return "mul";
    case Elementwise::Scale: return "scale";
    case Elementwise::Gelu: return "gelu";
    case Elementwise::Relu: return "relu";
    case Elementwise::Exp: return "exp";
    case Elementwise::Sigmoid: return "sigmoid";
    case Elementwise::Silu: return "silu";
  }
  return "elementwise";
}

void run(Recorder& rec, Elementwise op, const TensorView& a, const TensorView* b, float alpha,
         const TensorView& y) {
  const char* name = op_name(op);
  require_f32(a, name, "a");
  require_f32(y, name, "y");
  require(a.numel() == y.numel(), name, "a " + shape_string(a.shape) + " and y " + shape_string(y.shape) + " differ in size");
  require(a.numel() <= UINT32_MAX, name, "tensor too large for 32-bit indexing");
  int64_t b_len = 1;
  if (b) {
    require_f32(*b, name, "b");
    b_len = b->numel();
    require(b_len > 0 && a.numel() % b_len == 0, name,
            "b " + shape_string(b->shape) + " does not broadcast over a " + shape_string(a.shape));
  }
  Context& ctx = rec.ctx();
  const uint32_t local = 64;
  const Kernel& k = ctx.kernel({"elementwise",
                                {BindingKind::Storage, BindingKind::Storage, BindingKind::Storage},
                                sizeof(ElementwisePush),
                                {local, static_cast<uint32_t>(op)}});
  // Bindings stay within maxStorageBufferRange: split into chunks that are whole
  // multiples of b's length so the broadcast index restarts at 0 in every chunk.
  const uint64_t max_elems = ctx.caps().max_storage_buffer_range / 4;
  // Chunk offsets stay 256-byte aligned: whole multiples of lcm(b_len, 64) elements. A b as
  // large as a (no broadcast) is split with a, at the same offsets.
  const bool b_whole = b && b_len == a.numel();
  const uint64_t unit = b_whole ? 64 : std::lcm(uint64_t(b_len), uint64_t(64));
  require(unit <= max_elems, name, "the broadcast operand b is larger than one storage binding");
  const uint64_t chunk = max_elems / unit * unit;
  const uint64_t total = uint64_t(a.numel());
  if (total == 0) return;  // nothing to bind: Vulkan ranges must be non-empty
  for (uint64_t first = 0; first < total; first += chunk) {
    const uint64_t n = std::min(chunk, total - first);
    ElementwisePush push{static_cast<uint32_t>(n), static_cast<uint32_t>(b_whole ? n : b_len), alpha};
    const BufferSpan as = a.span.sub(first * 4, n * 4), ys = y.span.sub(first * 4, n * 4);
    const BufferSpan bs = !b ? as : b_whole ? b->span.sub(first * 4, n * 4) : b->span;
    rec.dispatch(k, {as, bs, ys}, push, {grid_groups(ctx, n, local)},
                 {name, shape_string(a.shape), double(n), double(n) * 4.0 * (b ? 3 : 2)});
  }
}

}  // namespace

void add(Recorder& rec, const TensorView& a, const TensorView& b, const TensorView& y) {
  run(rec, Elementwise::Add, a, &b, 1.0f, y);
}
void mul(Recorder& rec, const TensorView& a, const TensorView& b, const TensorView& y) {
  run(rec, Elementwise::Mul, a, &b, 1.0f, y);
}
void scale(Recorder& rec, const TensorView& a, float alpha, const TensorView& y) {
  run(rec, Elementwise::Scale, a, nullptr, alpha, y);
}
void unary(Recorder& rec, Elementwise op, const TensorView& a, const TensorView& y) {
  require(op != Elementwise::Add && op != Elementwise::Mul && op != Elementwise::Scale, "unary",
          "add/mul/scale are not unary ops");
  run(rec, op, a, nullptr, 1.0f, y);
}

}  // namespace vge::ops

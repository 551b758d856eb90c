#include "ops/elementwise.h"

#include "ops/common.h"
#include "ops/operand_reads.h"
#include "ops/row_chunks.h"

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
  int64_t b_len = 1;
  if (b) {
    require_f32(*b, name, "b");
    b_len = b->numel();
    require(b_len > 0 && a.numel() % b_len == 0, name,
            "b " + shape_string(b->shape) + " does not broadcast over a " + shape_string(a.shape));
  }
  Context& ctx = rec.ctx();
  const uint32_t local = 64;
  const int64_t total = a.numel();
  if (total == 0) return;  // nothing to bind: Vulkan ranges must be non-empty
  // A broadcast operand larger than one binding (a full-resolution pos embed of the DPT head,
  // one 518² frame of 128 channels): one same-size pass per repetition, each split with a.
  if (b && b_len < total && b_len > binding_limit_elements(ctx, DType::F32, VK_FORMAT_UNDEFINED) / 2) {
    const int64_t reps = total / b_len;
    const TensorView a2 = a.reshaped({reps, b_len}), y2 = y.reshaped({reps, b_len}), b1 = b->reshaped({b_len});
    for (int64_t r = 0; r < reps; ++r) run(rec, op, a2.rows(r, 1).reshaped({b_len}), &b1, alpha, y2.rows(r, 1).reshaped({b_len}));
    return;
  }
  const bool b_whole = b && b_len == total;
  const bool broadcast = b && !b_whole;
  // Whole vec4s where the sizes and offsets allow (every model tensor; a view starting inside a vec4
  // takes the float kernel): see the shader. With every operand on a vec4, so is every chunk's first
  // element. a and b as texels unless the device's texel views are smaller than its storage bindings
  // (Mali's 1 MiB minimum).
  const bool on_vec4s = a.span.offset % 16 == 0 && y.span.offset % 16 == 0 && (!b || b->span.offset % 16 == 0);
  const bool vec4 = total % 4 == 0 && (!broadcast || b_len % 4 == 0) && on_vec4s;
  const bool storage_reads = texel_views_smaller_than_storage(ctx);
  const VkFormat texel = vec4 && !storage_reads ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_UNDEFINED;
  const std::vector<uint32_t> spec{local, static_cast<uint32_t>(op), broadcast ? 1u : 0u};
  const BindingKind read = vec4 ? read_binding(storage_reads) : BindingKind::Storage;
  const Kernel& k = ctx.kernel({vec4 ? std::string("elementwise_v4") + reads_suffix(storage_reads) : std::string("elementwise"),
                                {read, read, BindingKind::Storage}, sizeof(ElementwisePush), spec});
  // Chunks are whole multiples of b's length, so the broadcast index restarts at 0 in each;
  // a b as large as a (no broadcast) is split with it; vec4 chunks hold whole vec4s.
  const TensorView a1 = a.reshaped({total, 1}), y1 = y.reshaped({total, 1});
  const RowOperand b_rows = !b ? whole("b (unused)", TensorView{a.span, {1}, DType::F32}, texel)
                            : b_whole ? rows_of("b", b->reshaped({total, 1}), texel)
                                      : whole("b", *b, texel);
  const int64_t granule = broadcast ? b_len : vec4 ? 4 : 1;
  const uint32_t q = vec4 ? 4 : 1;  // push constants count vec4s
  for (const RowChunk& c : row_chunks(ctx, name, total, {rows_of("a", a1, texel), b_rows, rows_of("y", y1)}, granule)) {
    const int64_t n = c.rows;
    ElementwisePush push{uint32_t(n / q), uint32_t((b_whole ? n : b_len) / q), alpha, uint32_t(c[0].first / q),
                         uint32_t(c[1].first / q), uint32_t(c[2].first / q)};
    // Unary ops bind a again where b would be (an aligned binding the shader never reads).
    const Binding a_bind(c[0].span, texel), b_bind = b ? Binding(c[1].span, texel) : a_bind;
    rec.dispatch(k, {a_bind, b_bind, c[2].span}, push, {grid_groups(ctx, n / q, local)},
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

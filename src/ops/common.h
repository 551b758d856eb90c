#pragma once
// Helpers shared by the op wrappers: shape checks and dispatch geometry.
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"
#include "runtime/vk_check.h"

namespace vge::ops {

// Throws "op: what" when the condition fails (shape and dtype contracts of an op).
inline void require(bool ok, const char* op, const std::string& what) {
  if (!ok) throw Error(std::string(op) + ": " + what);
}

inline void require_f32(const TensorView& t, const char* op, const char* name) {
  require(t.dtype == DType::F32, op, std::string(name) + " must be F32, got " + dtype_name(t.dtype));
}

// NHWC [F, H, W, C] fp32 (the DPT heads' and the tracker's feature maps).
inline void require_nhwc(const TensorView& t, const char* op, const char* name) {
  require_f32(t, op, name);
  require(t.shape.size() == 4, op, std::string(name) + " must be NHWC [F, H, W, C], got " + shape_string(t.shape));
}

inline void require_u32(int64_t v, const char* op) {
  require(v >= 0 && v < (int64_t(1) << 32), op, "index range beyond 32 bits");
}

// A kernel of `bindings` storage buffers and a 1D workgroup of `local` invocations.
inline const Kernel& storage_kernel(Context& ctx, const char* shader, size_t bindings, uint32_t push_size,
                                    uint32_t local) {
  return ctx.kernel({shader, std::vector<BindingKind>(bindings, BindingKind::Storage), push_size, {local}});
}

inline uint32_t ceil_div(uint64_t a, uint64_t b) { return static_cast<uint32_t>((a + b - 1) / b); }

// Workgroups for a grid-stride loop over `items` with `per_group` items each.
inline uint32_t grid_groups(const Context& ctx, uint64_t items, uint64_t per_group) {
  uint64_t g = (items + per_group - 1) / per_group;
  return static_cast<uint32_t>(std::min<uint64_t>(std::max<uint64_t>(g, 1), ctx.caps().max_workgroup_count[0]));
}

// Rows of a [rows, C] tensor (all leading dims flattened).
inline int64_t leading_rows(const TensorView& t) { return t.shape.empty() ? 1 : t.numel() / t.shape.back(); }

// The subgroup size kernels with one-subgroup workgroups are specialised for.
inline uint32_t subgroup_width(const Context& ctx) { return std::max<uint32_t>(ctx.caps().subgroup_size, 1); }

}  // namespace vge::ops

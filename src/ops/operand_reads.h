#pragma once
// Texel or storage reads (shaders/common/operand_reads.glsl). Ops bind their read-only operands as
// uniform texel buffers where the views fit maxTexelBufferElements (the fast path on llvmpipe, and
// one that reaches past maxStorageBufferRange), else as storage buffers, the shaders' "_sr"
// variants: a device that reports the spec minimum of 65,536 texels (Mali under panvk) takes that
// path for nearly every model dispatch. Storage bindings are limited by maxStorageBufferRange and
// aligned to minStorageBufferOffsetAlignment instead (ops/row_chunks.h with no texel format).
#include <cstdint>

#include "runtime/context.h"
#include "runtime/recorder.h"

namespace vge::ops {

// Whether `bytes` of data fit one texel view of `format`.
inline bool texel_view_fits(const Context& ctx, uint64_t bytes, VkFormat format) {
  return bytes / texel_format_bytes(format) <= ctx.caps().max_texel_buffer_elements;
}

// For ops that bind whole tensors' rows (chunked by ops/row_chunks.h either way): texel views unless
// the device's are smaller than its storage bindings (Mali's 1 MiB minimum would split every tensor).
inline bool texel_views_smaller_than_storage(const Context& ctx) {
  return uint64_t(ctx.caps().max_texel_buffer_elements) * 16 < uint64_t(ctx.caps().max_storage_buffer_range);
}

inline BindingKind read_binding(bool storage_reads) {
  return storage_reads ? BindingKind::Storage : BindingKind::UniformTexel;
}

// The shader name's suffix of the storage-read variant (shaders/CMakeLists.txt).
inline const char* reads_suffix(bool storage_reads) { return storage_reads ? "_sr" : ""; }

}  // namespace vge::ops

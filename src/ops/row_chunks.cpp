#include "ops/row_chunks.h"

#include <algorithm>

#include "ops/common.h"

namespace vge::ops {

namespace {

uint64_t offset_alignment(const Context& ctx, DType dtype, VkFormat texel) {
  const auto& caps = ctx.caps();
  const uint64_t esize = dtype_size(dtype);
  if (texel == VK_FORMAT_UNDEFINED) return std::max<uint64_t>({caps.min_storage_buffer_offset_alignment, esize, 1});
  // Texel views also start on whole texels, so the shader's `first` counts whole texels.
  return std::max<uint64_t>({caps.min_texel_buffer_offset_alignment, texel_format_bytes(texel), esize, 1});
}

// Elements a binding may hold before the alignment slack (shader indices are 32-bit).
int64_t raw_limit(const Context& ctx, DType dtype, VkFormat texel) {
  const auto& caps = ctx.caps();
  const uint64_t esize = dtype_size(dtype);
  const uint64_t bytes = texel == VK_FORMAT_UNDEFINED
                             ? caps.max_storage_buffer_range
                             : uint64_t(caps.max_texel_buffer_elements) * texel_format_bytes(texel);
  return int64_t(std::min<uint64_t>(bytes / esize, UINT32_MAX));
}

// The aligned binding over elements [begin, end) of `t`.
BoundOperand bind_range(const Context& ctx, const RowOperand& o, int64_t begin, int64_t end) {
  const uint64_t esize = dtype_size(o.tensor.dtype), align = offset_alignment(ctx, o.tensor.dtype, o.texel);
  const BufferSpan& s = o.tensor.span;
  const uint64_t abs_begin = s.offset + uint64_t(begin) * esize;
  const uint64_t bind_at = abs_begin - abs_begin % align;
  BufferSpan b = s;  // the same VkBuffer: a block's buffer covers the bytes below a view too
  b.offset = bind_at;
  b.size = s.offset + uint64_t(end) * esize - bind_at;
  if (b.host) b.host = s.host - (s.offset - bind_at);
  return {b, int64_t((abs_begin - bind_at) / esize)};
}

}  // namespace

RowOperand rows_of(const char* name, const TensorView& t, VkFormat texel) {
  const int64_t cols = t.shape.empty() ? 1 : t.shape.back();
  return RowOperand{name, t, 0, cols, cols, texel};
}

RowOperand whole(const char* name, const TensorView& t, VkFormat texel) {
  return RowOperand{name, t, 0, 0, 0, texel};
}

int64_t binding_limit_elements(const Context& ctx, DType dtype, VkFormat texel) {
  const int64_t slack = int64_t(offset_alignment(ctx, dtype, texel) / dtype_size(dtype)) - 1;
  return raw_limit(ctx, dtype, texel) - slack;
}

int64_t largest_binding_elements(const Context& ctx, DType dtype, VkFormat texel) {
  return std::max(binding_limit_elements(ctx, dtype, texel), binding_limit_elements(ctx, dtype, VK_FORMAT_UNDEFINED));
}

std::vector<RowChunk> row_chunks(const Context& ctx, const char* op, int64_t rows,
                                 std::initializer_list<RowOperand> operands, int64_t granule, int64_t max_rows) {
  std::vector<RowChunk> chunks;
  if (rows <= 0) return chunks;
  granule = std::max<int64_t>(granule, 1);
  int64_t chunk = std::min(rows, std::max<int64_t>(max_rows, 1));
  for (const RowOperand& o : operands) {
    const int64_t limit = binding_limit_elements(ctx, o.tensor.dtype, o.texel);
    const uint64_t esize = dtype_size(o.tensor.dtype);
    const auto too_big = [&](int64_t elements, const std::string& what) {
      return Error(std::string(op) + ": " + o.name + " " + shape_string(o.tensor.shape) + ": " + what + " of " +
                   format_bytes(uint64_t(elements) * esize) + " exceeds one binding (" +
                   format_bytes(uint64_t(limit) * esize) + " usable of " +
                   (o.texel == VK_FORMAT_UNDEFINED ? "maxStorageBufferRange" : "maxTexelBufferElements") + ")");
    };
    if (o.row_stride == 0) {
      const int64_t extent = o.row_extent ? o.row_extent : o.tensor.numel() - o.first;
      if (extent > limit) throw too_big(extent, "the range every row reads");
      continue;
    }
    // (n - 1) * stride + extent <= limit
    const int64_t fit = o.row_extent > limit ? 0 : (limit - o.row_extent) / o.row_stride + 1;
    if (fit < std::min(granule, rows))
      throw too_big((std::min(granule, rows) - 1) * o.row_stride + o.row_extent,
                    granule > 1 ? std::to_string(granule) + " rows (the smallest unit this op splits)" : "one row");
    chunk = std::min(chunk, fit);
  }
  if (chunk < rows && chunk >= granule) chunk -= chunk % granule;
  for (int64_t r0 = 0; r0 < rows; r0 += chunk) {
    RowChunk c;
    c.first_row = r0;
    c.rows = std::min(chunk, rows - r0);
    for (const RowOperand& o : operands) {
      if (o.row_stride == 0 && o.first == 0 && o.row_extent == 0) {
        // A whole tensor binds as it is (shaders index it from 0; tensors start aligned).
        c.operands.push_back({o.tensor.span.sub(0, o.tensor.bytes()), 0});
      } else if (o.row_stride == 0) {
        c.operands.push_back(bind_range(ctx, o, o.first, o.first + o.row_extent));
      } else {
        const int64_t begin = o.first + r0 * o.row_stride;
        c.operands.push_back(bind_range(ctx, o, begin, begin + (c.rows - 1) * o.row_stride + o.row_extent));
      }
    }
    chunks.push_back(std::move(c));
  }
  return chunks;
}

}  // namespace vge::ops

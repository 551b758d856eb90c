#pragma once
// One way to bind a big tensor. An op whose bindings grow with its rows (tokens, frames,
// pixels) records one dispatch per chunk of rows; each binding then covers only the range the
// chunk's rows touch, starts at an offset the device accepts (minStorageBufferOffsetAlignment,
// minTexelBufferOffsetAlignment) and stays within maxStorageBufferRange / maxTexelBufferElements,
// whatever the frame count. Because a chunk's first element rarely sits on an aligned offset, the
// binding starts at the aligned offset below it and the shader adds `first` (a push constant)
// to its indices. Every op that binds a tensor growing with S goes through row_chunks(); the
// recorder refuses any binding past the limits (Recorder::check_binding), so an op that forgot
// fails loudly, naming itself, instead of reading out of range.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/tensor.h"

namespace vge::ops {

// How one binding's range follows the rows: row r touches elements
// [first + r*row_stride, first + r*row_stride + row_extent) of `tensor` (elements of its dtype).
// row_stride 0: the same range for every row (a weight, a table), bound whole.
struct RowOperand {
  const char* name = "";  // for errors: "qkv", "x", ...
  TensorView tensor;
  int64_t first = 0;
  int64_t row_stride = 0;
  int64_t row_extent = 0;                // 0 with row_stride 0: the whole tensor
  VkFormat texel = VK_FORMAT_UNDEFINED;  // bound as a uniform texel buffer of this format (its limit counts texels)
};

// Row operand helpers for the common shapes.
// Rows of a [rows, cols] tensor (cols = its last dim; leading dims flattened).
RowOperand rows_of(const char* name, const TensorView& t, VkFormat texel = VK_FORMAT_UNDEFINED);
// Every row reads the whole tensor (weights, tables, broadcast operands): bound as it is, `first` 0.
RowOperand whole(const char* name, const TensorView& t, VkFormat texel = VK_FORMAT_UNDEFINED);

struct BoundOperand {
  BufferSpan span;     // what to bind
  int64_t first = 0;   // index (elements of the tensor's dtype) of the chunk's first row's first element inside span
};

struct RowChunk {
  int64_t first_row = 0, rows = 0;
  std::vector<BoundOperand> operands;  // in the order given to row_chunks

  const BoundOperand& operator[](size_t i) const { return operands.at(i); }
};

// Splits `rows` into consecutive chunks as large as every operand's binding limit allows (and at
// most `max_rows`), each a multiple of `granule` rows (whole frames, whole broadcast periods),
// and binds every operand for each chunk. Throws "op: <name> ..." naming the tensor and the sizes
// when not even one granule fits, or a whole-bound operand is larger than one binding.
std::vector<RowChunk> row_chunks(const Context& ctx, const char* op, int64_t rows,
                                 std::initializer_list<RowOperand> operands, int64_t granule = 1,
                                 int64_t max_rows = INT64_MAX);

// Elements of one binding of this kind for a tensor of `dtype` (storage: bytes / size; texel:
// texels × components), after the alignment slack a chunk may lose. Exposed for tests.
int64_t binding_limit_elements(const Context& ctx, DType dtype, VkFormat texel);

// The larger of binding_limit_elements for a texel view of `texel` and for a storage binding: how
// much of one tensor an op that has both kinds of reads can bind whole (beyond it, the op splits).
int64_t largest_binding_elements(const Context& ctx, DType dtype, VkFormat texel);

// Rows of `row_bytes` each after which an offset is again a multiple of 256 bytes (the largest
// minStorageBufferOffsetAlignment the spec allows): chunks of a multiple of it start where any
// device can bind them.
inline int64_t rows_to_256_bytes(uint64_t row_bytes) {
  uint64_t rows = 1;
  while ((rows * row_bytes) % 256 != 0) rows *= 2;
  return int64_t(rows);
}

}  // namespace vge::ops

#pragma once
// GEMM weights on the device, in the formats the GEMM kernels read directly (quantised weights
// stay quantised in device memory; shaders/gemm_rotate.comp and gemm_tiled.comp dequantise in registers):
//   F32  [N, K] fp32, exactly the nn.Linear weight (no copy: any F32 TensorView is one)
//   F16  [N, K] fp16                                  Ŵ = w
//   I8   [N, K] int8 + fp32 scale s[N] (+ mean μ[N])  Ŵ = q·s[n] + μ[n]
//   I8G  [N, K] int8 + per group of G along K one fp32 scale   Ŵ = q·s[n, k/G]
//        (G a multiple of 16, one rotate/coopmat texel; K need not be a multiple of G)
//   I4   [N, K] int4 (two per byte, even k in the low nibble, two's complement -8..7)
//        + per group of G along K one half2 (s, o)    Ŵ = q·s[n, k/G] + o[n, k/G]
// Quantised rows are padded with zeros to whole 16-byte texels (the kernels fetch a row 16 bytes
// at a time). Uploads also pick the device's order: on CPU devices, the rotate kernel's packed
// order (pack_rotated; see shaders/gemm_rotate.comp), elsewhere plain rows. Both are device-layout
// details: hosts pass unpadded row-major [N, K] values.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/context.h"
#include "runtime/tensor.h"

namespace vge::ops {

enum class WeightFormat : uint8_t { F32, F16, I8, I4, I8G };

const char* weight_format_name(WeightFormat f);  // "f32", "f16", "int8", "int4", "int8g"
// Accepts the names above; false otherwise.
bool parse_weight_format(std::string_view s, WeightFormat& out);

// Weight values per 32-bit word: 1, 2, 4 (both int8), 8.
int64_t weight_values_per_word(WeightFormat f);
// 32-bit words per device row: K for F32, else K rounded up to a whole 16-byte texel.
int64_t weight_row_words(WeightFormat f, int64_t K);

struct GemmWeight {
  WeightFormat format = WeightFormat::F32;
  int64_t N = 0, K = 0;
  int64_t row_words = 0;  // 32-bit words per row in `data`
  BufferSpan data;        // N * row_words words
  BufferSpan channel;     // I8: s[0..N) then, with has_mean, μ[0..N) (fp32)
  BufferSpan groups;      // I4: [N, n_groups] packHalf2x16(s, o); I8G: [N, n_groups] fp32 s
  bool has_mean = false;
  int64_t group_size = 0, n_groups = 0;
  uint32_t packed_lanes = 0;  // 0: plain rows; S: pack_rotated order for S-lane subgroups

  GemmWeight() = default;
  // An fp32 [N, K] tensor as a GEMM weight (what every unquantised Linear uses).
  GemmWeight(const TensorView& w);  // NOLINT: implicit on purpose, a fp32 weight view is a GemmWeight
  uint64_t device_bytes() const { return data.size + channel.size + groups.size; }
};

// Device tensors of a converted or quantised weight; `weight` views them.
struct GemmWeightTensors {
  Tensor data, channel, groups;
  GemmWeight weight;
};

// The rotate kernel's weight order: rows of `row_words` 32-bit words (a multiple of 4) regrouped
// so that the S lanes' texels of one step are adjacent (shaders/gemm_rotate.comp). Rows are
// padded to `*packed_row_words` (a multiple of 4·S) and N to a multiple of S, with zeros.
std::vector<uint32_t> pack_rotated(const uint32_t* rows, int64_t N, int64_t row_words, uint32_t S,
                                   int64_t* packed_row_words);

// Host → device, in the device's order (see the top). Inputs are unpadded row-major [N, K]
// values (int4: [N, ceil(K/2)] bytes), at any alignment (read with memcpy: a file mapping will do). `name` labels
// the tensors in memory errors.
GemmWeightTensors upload_weight_f32(Context& ctx, const float* w, int64_t N, int64_t K, const std::string& name);
GemmWeightTensors upload_weight_f16(Context& ctx, const uint16_t* w, int64_t N, int64_t K, const std::string& name);
GemmWeightTensors upload_weight_i8(Context& ctx, const int8_t* q, const float* scale, const float* mean, int64_t N,
                                   int64_t K, const std::string& name);
// int8 with one fp32 scale per group of `group_size` (a multiple of 16) along K: scales [N, ceil(K/G)].
GemmWeightTensors upload_weight_i8g(Context& ctx, const int8_t* q, const float* scales, int64_t N, int64_t K,
                                    int64_t group_size, const std::string& name);
GemmWeightTensors upload_weight_i4(Context& ctx, const uint8_t* packed, const uint32_t* group_params, int64_t N,
                                   int64_t K, int64_t group_size, const std::string& name);

}  // namespace vge::ops

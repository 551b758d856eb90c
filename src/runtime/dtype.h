#pragma once
// Element types and shapes, shared by the device tensors (runtime/tensor.h) and
// the host-only libraries (io: safetensors, model: checkpoint specs). Vulkan-free
// on purpose: io must build and test without a GPU. Also the fp16/bf16 <-> fp32
// scalar conversions, so every reader and writer rounds the same way.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vge {

// Names and sizes as the safetensors format spells them ("F32", "BF16", ...).
enum class DType : uint8_t { F32, F16, BF16, I8, U8, I32, I64 };

inline size_t dtype_size(DType t) {
  switch (t) {
    case DType::F32: case DType::I32: return 4;
    case DType::F16: case DType::BF16: return 2;
    case DType::I8: case DType::U8: return 1;
    case DType::I64: return 8;
  }
  return 0;
}

inline const char* dtype_name(DType t) {
  switch (t) {
    case DType::F32: return "F32";
    case DType::F16: return "F16";
    case DType::BF16: return "BF16";
    case DType::I8: return "I8";
    case DType::U8: return "U8";
    case DType::I32: return "I32";
    case DType::I64: return "I64";
  }
  return "?";
}

// Row-major, outermost dimension first (PyTorch order).
using Shape = std::vector<int64_t>;

inline int64_t numel(const Shape& s) {
  int64_t n = 1;
  for (auto d : s) n *= d;
  return n;
}

// "[3072, 1024]"; "[]" for a scalar.
inline std::string shape_string(const Shape& s) {
  std::string r = "[";
  for (size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

// --- scalar conversions (IEEE binary16 and bfloat16) ---

inline float bf16_to_f32(uint16_t h) { return std::bit_cast<float>(uint32_t(h) << 16); }

inline float f16_to_f32(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000) << 16;
  const uint32_t exp = (h >> 10) & 0x1f;
  uint32_t mant = h & 0x3ff;
  if (exp == 0x1f) return std::bit_cast<float>(sign | 0x7f800000u | (mant << 13));  // inf / nan
  if (exp != 0) return std::bit_cast<float>(sign | ((exp + 112) << 23) | (mant << 13));
  if (mant == 0) return std::bit_cast<float>(sign);  // +-0
  // Subnormal half: normalise into a float (which has the range to hold it exactly).
  int e = -1;
  do {
    ++e;
    mant <<= 1;
  } while ((mant & 0x400) == 0);
  return std::bit_cast<float>(sign | uint32_t(112 - e) << 23 | ((mant & 0x3ff) << 13));
}

// Round to nearest even, as PyTorch's .half() does; overflow gives +-inf, nan stays nan.
inline uint16_t f32_to_f16(float f) {
  const uint32_t x = std::bit_cast<uint32_t>(f);
  const uint16_t sign = uint16_t((x >> 16) & 0x8000);
  const uint32_t abs = x & 0x7fffffffu;
  if (abs > 0x7f800000u) return sign | 0x7e00;     // nan (quiet)
  if (abs >= 0x477ff000u) return sign | 0x7c00;    // rounds to >= 65520: inf
  if (abs >= 0x38800000u) {                        // normal half range (>= 2^-14)
    const uint32_t rounded = abs + 0xfff + ((abs >> 13) & 1);
    return sign | uint16_t((rounded - 0x38000000u) >> 13);
  }
  if (abs < 0x33000000u) return sign;              // below half the smallest subnormal: +-0
  // Subnormal half: shift the implicit-one mantissa into place, rounding to nearest even.
  const uint32_t e = abs >> 23;
  const uint32_t mant = (abs & 0x7fffff) | 0x800000;
  const uint32_t shift = 126 - e;  // 14..24
  const uint32_t half = 1u << (shift - 1);
  const uint32_t rem = mant & ((1u << shift) - 1);
  uint32_t r = mant >> shift;
  if (rem > half || (rem == half && (r & 1))) ++r;
  return sign | uint16_t(r);
}

// Round to nearest even, as PyTorch's .bfloat16() does; nan stays nan.
inline uint16_t f32_to_bf16(float f) {
  const uint32_t x = std::bit_cast<uint32_t>(f);
  if ((x & 0x7fffffffu) > 0x7f800000u) return uint16_t((x >> 16) | 0x40);
  return uint16_t((x + 0x7fff + ((x >> 16) & 1)) >> 16);
}

}  // namespace vge

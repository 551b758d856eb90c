#pragma once
// A GEMM test's weight in a device format, with the fp32 values it represents (what the kernel
// multiplies by: the reference's weights). Shared by the GEMM tests (weight formats, fp16
// activations, cooperative matrix).
#include <vector>

#include "ops/gemm_weight.h"
#include "quant/weight_quant.h"
#include "runtime/dtype.h"

namespace vge::test {

struct TestWeight {
  ops::GemmWeightTensors device;
  std::vector<float> values;  // [N, K] as the device format represents them
};

// w [N, K] fp32 as `fmt`: fp32 (the prepared order), fp16 (rounded), int8 (per-row means allowed
// when `variant`), int4 (groups of `group` along K, offsets when `variant`).
inline TestWeight upload_test_weight(Context& ctx, ops::WeightFormat fmt, const std::vector<float>& w, int64_t N,
                                     int64_t K, bool variant = true, int64_t group = 32) {
  TestWeight t;
  switch (fmt) {
    case ops::WeightFormat::F32:
      t.device = ops::upload_weight_f32(ctx, w.data(), N, K, "w");
      t.values = w;
      break;
    case ops::WeightFormat::F16: {
      std::vector<uint16_t> h(w.size());
      t.values.resize(w.size());
      for (size_t i = 0; i < w.size(); ++i) t.values[i] = f16_to_f32(h[i] = f32_to_f16(w[i]));
      t.device = ops::upload_weight_f16(ctx, h.data(), N, K, "w");
      break;
    }
    case ops::WeightFormat::I8: {
      const auto q = quant::quantize_int8(w, N, K, variant);
      t.device = ops::upload_weight_i8(ctx, q.q.data(), q.scale.data(), q.mean.empty() ? nullptr : q.mean.data(), N, K,
                                       "w");
      t.values = quant::dequantize(q);
      break;
    }
    case ops::WeightFormat::I4: {
      const auto q = quant::quantize_int4(w, N, K, group, variant);
      t.device = ops::upload_weight_i4(ctx, q.packed.data(), q.params.data(), N, K, group, "w");
      t.values = quant::dequantize(q);
      break;
    }
  }
  return t;
}

}  // namespace vge::test

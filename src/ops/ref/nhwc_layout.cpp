#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> nchw_to_nhwc(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W) {
  std::vector<float> y(x.size());
  for (int64_t f = 0; f < F; ++f)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t i = 0; i < H * W; ++i) y[(f * H * W + i) * C + c] = x[(f * C + c) * H * W + i];
  return y;
}

std::vector<float> nhwc_to_nchw(std::span<const float> x, int64_t F, int64_t H, int64_t W, int64_t C) {
  std::vector<float> y(x.size());
  for (int64_t f = 0; f < F; ++f)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t i = 0; i < H * W; ++i) y[(f * C + c) * H * W + i] = x[(f * H * W + i) * C + c];
  return y;
}

}  // namespace vge::ref

#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> avg_pool2x2_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W) {
  const int64_t OH = H / 2, OW = W / 2;
  std::vector<float> y(size_t(F * C * OH * OW));
  for (int64_t fc = 0; fc < F * C; ++fc)
    for (int64_t oy = 0; oy < OH; ++oy)
      for (int64_t ox = 0; ox < OW; ++ox) {
        const float* p = x.data() + fc * H * W + 2 * oy * W + 2 * ox;
        y[(fc * OH + oy) * OW + ox] = (((p[0] + p[1]) + p[W]) + p[W + 1]) / 4.f;
      }
  return y;
}

}  // namespace vge::ref

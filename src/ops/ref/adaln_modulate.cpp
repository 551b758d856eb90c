#include "ops/ref/reference.h"

namespace vge::ref {

void adaln_modulate(std::span<const float> x, std::span<const float> mod, int64_t rows, int64_t C, float eps,
                    std::span<float> y) {
  std::vector<float> n(rows * C);
  layer_norm(x, {}, {}, rows, C, eps, n);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < C; ++c) {
      const double shift = mod[r * 3 * C + c], scale = mod[r * 3 * C + C + c], gate = mod[r * 3 * C + 2 * C + c];
      y[r * C + c] = float(gate * (n[r * C + c] * (1.0 + scale) + shift) + x[r * C + c]);
    }
}

}  // namespace vge::ref

#include "ops/ref/reference.h"

#include <algorithm>
#include <cmath>

namespace vge::ref {

void attention_qkv(std::span<const float> qkv, int64_t B, int64_t N, int64_t H, int64_t d, float scale,
                   std::span<float> o) {
  const int64_t C = H * d;
  std::vector<double> p(N);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t h = 0; h < H; ++h)
      for (int64_t i = 0; i < N; ++i) {
        const float* q = qkv.data() + (b * N + i) * 3 * C + h * d;
        double m = -INFINITY;
        for (int64_t j = 0; j < N; ++j) {
          const float* k = qkv.data() + (b * N + j) * 3 * C + C + h * d;
          double s = 0;
          for (int64_t e = 0; e < d; ++e) s += double(q[e]) * k[e];
          p[j] = s * scale;
          m = std::max(m, p[j]);
        }
        double sum = 0;
        for (int64_t j = 0; j < N; ++j) sum += (p[j] = std::exp(p[j] - m));
        for (int64_t e = 0; e < d; ++e) {
          double acc = 0;
          for (int64_t j = 0; j < N; ++j) acc += p[j] * qkv[(b * N + j) * 3 * C + 2 * C + h * d + e];
          o[(b * N + i) * C + h * d + e] = float(acc / sum);
        }
      }
}

}  // namespace vge::ref

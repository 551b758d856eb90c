#include <algorithm>
#include <cmath>

#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> kcenter_min_distances(std::span<const float> x, int64_t n, int64_t d,
                                         std::span<const int64_t> centres) {
  std::vector<float> out(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    if (std::find(centres.begin(), centres.end(), i) != centres.end()) {
      out[size_t(i)] = -1.f;
      continue;
    }
    double best = 1e300;
    for (int64_t c : centres) {
      double s = 0;
      for (int64_t j = 0; j < d; ++j) {
        const double v = double(x[size_t(i * d + j)]) - x[size_t(c * d + j)];
        s += v * v;
      }
      best = std::min(best, s);
    }
    out[size_t(i)] = float(best);
  }
  return out;
}

}  // namespace vge::ref

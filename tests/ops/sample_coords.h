#pragma once
// Random sample points for the tracker's sampling tests (sample_points_bilinear, corr_sample).
#include <cstdint>
#include <vector>

#include "support/gpu_fixture.h"

namespace vge::test {

// Coordinates spread over [-margin, size - 1 + margin] (outside points exercise the padding).
inline std::vector<float> random_coords(int64_t P, int64_t H, int64_t W, float margin, uint32_t seed) {
  auto u = random_floats(size_t(2 * P), seed, 0.f, 1.f);
  for (int64_t p = 0; p < P; ++p) {
    u[2 * p] = -margin + u[2 * p] * (float(W - 1) + 2 * margin);
    u[2 * p + 1] = -margin + u[2 * p + 1] * (float(H - 1) + 2 * margin);
  }
  return u;
}

}  // namespace vge::test

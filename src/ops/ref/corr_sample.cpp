#include "ops/ref/reference.h"

#include <algorithm>
#include <cmath>

namespace vge::ref {

std::vector<float> corr_sample_level(std::span<const float> fmaps, int64_t S, int64_t C, int64_t H, int64_t W,
                                     std::span<const float> targets, std::span<const float> coords, int64_t N,
                                     float level_scale, int64_t radius) {
  const int64_t side = 2 * radius + 1, R = side * side;
  std::vector<float> out(size_t(S * N * R));
  std::vector<float> corr(size_t(H * W)), grid(size_t(R * 2));
  for (int64_t s = 0; s < S; ++s)
    for (int64_t n = 0; n < N; ++n) {
      // compute_corr_level: <target, fmap[:, y, x]> / sqrt(C) over the whole map.
      const float* t = targets.data() + (s * N + n) * C;
      for (int64_t i = 0; i < H * W; ++i) {
        double acc = 0;
        for (int64_t c = 0; c < C; ++c) acc += double(t[c]) * fmaps[(s * C + c) * H * W + i];
        corr[i] = float(acc) / std::sqrt(float(C));
      }
      // delta[i][j] = (dy[i], dx[j]) added to (x, y).
      const float cx = coords[(s * N + n) * 2] * level_scale, cy = coords[(s * N + n) * 2 + 1] * level_scale;
      for (int64_t i = 0; i < side; ++i)
        for (int64_t j = 0; j < side; ++j) {
          grid[(i * side + j) * 2] = cx + float(i - radius);
          grid[(i * side + j) * 2 + 1] = cy + float(j - radius);
        }
      const auto v = bilinear_sampler_nchw(corr, 1, 1, H, W, grid, R, false);
      std::copy(v.begin(), v.end(), out.begin() + (s * N + n) * R);
    }
  return out;
}

}  // namespace vge::ref

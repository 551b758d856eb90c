#include "ops/ref/reference.h"

#include <cmath>

namespace vge::ref {

void qk_norm_rope(std::vector<float>& qkv, int64_t tokens, int64_t heads, int64_t d, std::span<const float> q_norm,
                  std::span<const float> k_norm, float eps, bool rope, float base, int64_t P, int64_t patch_start,
                  int64_t grid_w) {
  const int64_t C = heads * d, half = d / 2;
  std::vector<double> v(d), out(d);
  for (int64_t t = 0; t < tokens; ++t)
    for (int64_t which = 0; which < 2; ++which)
      for (int64_t h = 0; h < heads; ++h) {
        float* x = qkv.data() + t * 3 * C + which * C + h * d;
        for (int64_t i = 0; i < d; ++i) v[i] = x[i];
        auto norm = which == 0 ? q_norm : k_norm;
        if (!norm.empty()) {
          double mean = 0, var = 0;
          for (double e : v) mean += e;
          mean /= double(d);
          for (double e : v) var += (e - mean) * (e - mean);
          const double rstd = 1.0 / std::sqrt(var / double(d) + eps);
          // The fp32 port normalises in fp32; round here too so both sides rotate the same values.
          for (int64_t i = 0; i < d; ++i) v[i] = float(float((v[i] - mean) * rstd) * norm[i] + norm[d + i]);
        }
        if (rope) {
          const int64_t tl = t % P;
          int64_t pos[2] = {0, 0};
          if (tl >= patch_start) pos[0] = (tl - patch_start) / grid_w + 1, pos[1] = (tl - patch_start) % grid_w + 1;
          for (int part = 0; part < 2; ++part) {
            const double* xh = v.data() + part * half;
            for (int64_t i = 0; i < half; ++i) {
              const int64_t j = i % (half / 2);
              const float inv_freq = 1.0f / std::pow(base, float(2 * j) / float(half));
              const float angle = float(pos[part]) * inv_freq;
              const double rot = i < half / 2 ? -xh[i + half / 2] : xh[i - half / 2];
              out[part * half + i] = xh[i] * std::cos(double(angle)) + rot * std::sin(double(angle));
            }
          }
          v = out;
        }
        for (int64_t i = 0; i < d; ++i) x[i] = float(v[i]);
      }
}

}  // namespace vge::ref

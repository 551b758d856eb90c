#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> patch_im2col(std::span<const float> images, int64_t F, int64_t H, int64_t W, int64_t ps,
                                const float mean[3], const float std_[3]) {
  const int64_t gh = H / ps, gw = W / ps, K = 3 * ps * ps;
  std::vector<float> col(size_t(F * gh * gw * K));
  for (int64_t f = 0; f < F; ++f)
    for (int64_t p = 0; p < gh * gw; ++p)
      for (int64_t c = 0; c < 3; ++c)
        for (int64_t ky = 0; ky < ps; ++ky)
          for (int64_t kx = 0; kx < ps; ++kx) {
            const int64_t y = (p / gw) * ps + ky, x = (p % gw) * ps + kx;
            const float v = images[size_t(((f * 3 + c) * H + y) * W + x)];
            col[size_t((f * gh * gw + p) * K + (c * ps + ky) * ps + kx)] = (v - mean[c]) / std_[c];
          }
  return col;
}


void patch_embed_conv(std::span<const float> images, int64_t F, int64_t H, int64_t W, int64_t k,
                      std::span<const float> weight, std::span<const float> bias, int64_t C, const float mean[3],
                      const float std_[3], std::span<float> out) {
  const int64_t gh = H / k, gw = W / k;
  for (int64_t f = 0; f < F; ++f)
    for (int64_t py = 0; py < gh; ++py)
      for (int64_t px = 0; px < gw; ++px)
        for (int64_t o = 0; o < C; ++o) {
          double s = bias.empty() ? 0.0 : bias[o];
          for (int64_t c = 0; c < 3; ++c)
            for (int64_t ky = 0; ky < k; ++ky)
              for (int64_t kx = 0; kx < k; ++kx) {
                const double v = (images[((f * 3 + c) * H + py * k + ky) * W + px * k + kx] - mean[c]) / std_[c];
                s += v * weight[((o * 3 + c) * k + ky) * k + kx];
              }
          out[((f * gh + py) * gw + px) * C + o] = float(s);
        }
}

}  // namespace vge::ref

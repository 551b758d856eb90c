#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> conv2d_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W,
                               std::span<const float> w, std::span<const float> bias, int64_t OC, int64_t KH,
                               int64_t KW, int64_t stride, int64_t pad) {
  const int64_t OH = (H + 2 * pad - KH) / stride + 1, OW = (W + 2 * pad - KW) / stride + 1;
  std::vector<float> y(F * OC * OH * OW);
  for (int64_t f = 0; f < F; ++f)
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t oy = 0; oy < OH; ++oy)
        for (int64_t ox = 0; ox < OW; ++ox) {
          double s = bias.empty() ? 0.0 : bias[o];
          for (int64_t c = 0; c < C; ++c)
            for (int64_t ky = 0; ky < KH; ++ky)
              for (int64_t kx = 0; kx < KW; ++kx) {
                const int64_t iy = oy * stride - pad + ky, ix = ox * stride - pad + kx;
                if (iy < 0 || ix < 0 || iy >= H || ix >= W) continue;
                s += double(x[((f * C + c) * H + iy) * W + ix]) * w[((o * C + c) * KH + ky) * KW + kx];
              }
          y[((f * OC + o) * OH + oy) * OW + ox] = float(s);
        }
  return y;
}

}  // namespace vge::ref

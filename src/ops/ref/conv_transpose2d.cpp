#include "ops/ref/reference.h"

namespace vge::ref {

std::vector<float> conv_transpose2d_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W,
                                         std::span<const float> w, std::span<const float> bias, int64_t OC, int64_t k) {
  const int64_t OH = H * k, OW = W * k;
  std::vector<float> y(F * OC * OH * OW);
  for (int64_t f = 0; f < F; ++f)
    for (int64_t o = 0; o < OC; ++o)
      for (int64_t Y = 0; Y < OH; ++Y)
        for (int64_t X = 0; X < OW; ++X) {
          double s = bias.empty() ? 0.0 : bias[o];
          for (int64_t c = 0; c < C; ++c)
            s += double(x[((f * C + c) * H + Y / k) * W + X / k]) * w[((c * OC + o) * k + Y % k) * k + X % k];
          y[((f * OC + o) * OH + Y) * OW + X] = float(s);
        }
  return y;
}

}  // namespace vge::ref

#include "ops/ref/reference.h"

#include <algorithm>

namespace vge::ref {

std::vector<float> resize_bilinear_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t IH, int64_t IW,
                                        int64_t OH, int64_t OW) {
  std::vector<float> y(F * C * OH * OW);
  const double sy = OH > 1 ? double(IH - 1) / double(OH - 1) : 0, sx = OW > 1 ? double(IW - 1) / double(OW - 1) : 0;
  for (int64_t fc = 0; fc < F * C; ++fc)
    for (int64_t oy = 0; oy < OH; ++oy)
      for (int64_t ox = 0; ox < OW; ++ox) {
        const double fy = sy * oy, fx = sx * ox;
        const int64_t y0 = std::min<int64_t>(int64_t(fy), IH - 1), x0 = std::min<int64_t>(int64_t(fx), IW - 1);
        const int64_t y1 = std::min(y0 + 1, IH - 1), x1 = std::min(x0 + 1, IW - 1);
        const double ly = fy - y0, lx = fx - x0;
        const float* p = x.data() + fc * IH * IW;
        y[(fc * OH + oy) * OW + ox] = float((1 - ly) * ((1 - lx) * p[y0 * IW + x0] + lx * p[y0 * IW + x1]) +
                                            ly * ((1 - lx) * p[y1 * IW + x0] + lx * p[y1 * IW + x1]));
      }
  return y;
}

}  // namespace vge::ref

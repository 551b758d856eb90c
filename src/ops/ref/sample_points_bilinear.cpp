#include "ops/ref/reference.h"

#include <algorithm>
#include <cmath>

namespace vge::ref {

std::vector<float> bilinear_sampler_nchw(std::span<const float> input, int64_t B, int64_t C, int64_t H, int64_t W,
                                         std::span<const float> coords, int64_t R, bool border) {
  std::vector<float> out(size_t(B * C * R));
  // bilinear_sampler: coords * 2 / max(size - 1, 1) - 1, then grid_sample(align_corners=True)
  // unnormalises by ((g + 1) / 2) * (size - 1).
  const float scale_x = 2.f / float(std::max<int64_t>(W - 1, 1)), scale_y = 2.f / float(std::max<int64_t>(H - 1, 1));
  for (int64_t b = 0; b < B; ++b)
    for (int64_t r = 0; r < R; ++r) {
      const float gx = coords[(b * R + r) * 2] * scale_x - 1.f, gy = coords[(b * R + r) * 2 + 1] * scale_y - 1.f;
      float ix = (gx + 1.f) / 2.f * float(W - 1), iy = (gy + 1.f) / 2.f * float(H - 1);
      if (border) {
        ix = std::clamp(ix, 0.f, float(W - 1));
        iy = std::clamp(iy, 0.f, float(H - 1));
      }
      const int64_t x0 = int64_t(std::floor(ix)), y0 = int64_t(std::floor(iy)), x1 = x0 + 1, y1 = y0 + 1;
      const float nw = (float(x1) - ix) * (float(y1) - iy), ne = (ix - float(x0)) * (float(y1) - iy);
      const float sw = (float(x1) - ix) * (iy - float(y0)), se = (ix - float(x0)) * (iy - float(y0));
      auto in = [&](int64_t yy, int64_t xx) { return yy >= 0 && yy < H && xx >= 0 && xx < W; };
      for (int64_t c = 0; c < C; ++c) {
        const float* p = input.data() + (b * C + c) * H * W;
        float v = 0;
        if (in(y0, x0)) v += p[y0 * W + x0] * nw;
        if (in(y0, x1)) v += p[y0 * W + x1] * ne;
        if (in(y1, x0)) v += p[y1 * W + x0] * sw;
        if (in(y1, x1)) v += p[y1 * W + x1] * se;
        out[(b * C + c) * R + r] = v;
      }
    }
  return out;
}

}  // namespace vge::ref

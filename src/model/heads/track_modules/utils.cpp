#include "model/heads/track_modules/utils.h"

#include <algorithm>
#include <cmath>

#include "runtime/vk_check.h"

namespace vge::model::track {

std::vector<float> get_2d_embedding(const std::vector<float>& xy, int64_t C) {
  if (C % 2 != 0) throw Error("get_2d_embedding: C must be even, got " + std::to_string(C));
  const int64_t P = int64_t(xy.size()) / 2, half = C / 2;
  // torch.arange(0, C, 2, dtype=float32) * (1000.0 / C): both factors in fp32.
  std::vector<float> freq(static_cast<size_t>(half));
  for (int64_t k = 0; k < half; ++k) freq[size_t(k)] = float(2 * k) * float(1000.0 / double(C));
  std::vector<float> pe(size_t(P * 2 * C));
  for (int64_t p = 0; p < P; ++p)
    for (int64_t axis = 0; axis < 2; ++axis) {
      const float v = xy[size_t(2 * p + axis)];
      float* o = pe.data() + p * 2 * C + axis * C;
      for (int64_t k = 0; k < half; ++k) {
        const float arg = v * freq[size_t(k)];  // fp32 product, as torch
        o[2 * k] = float(std::sin(double(arg)));
        o[2 * k + 1] = float(std::cos(double(arg)));
      }
    }
  return pe;
}

namespace {
// get_1d_sincos_pos_embed_from_grid(D, pos) at one position: [sin(pos·ω), cos(pos·ω)], ω in
// double as the reference (omega is float64 there), the result rounded to fp32.
void sincos_1d(double pos, int64_t D, float* out) {
  const int64_t quarter = D / 2;
  for (int64_t k = 0; k < quarter; ++k) {
    const double omega = 1.0 / std::pow(10000.0, double(k) / (double(D) / 2.0));
    out[k] = float(std::sin(pos * omega));
    out[quarter + k] = float(std::cos(pos * omega));
  }
}
}  // namespace

std::vector<float> sampled_sincos_pos_embed(const std::vector<float>& xy, int64_t C, int64_t H, int64_t W) {
  if (C % 4 != 0) throw Error("sampled_sincos_pos_embed: C must be a multiple of 4, got " + std::to_string(C));
  const int64_t P = int64_t(xy.size()) / 2;
  std::vector<float> out(static_cast<size_t>(P * C), 0.f), corner(static_cast<size_t>(C));
  auto embed_at = [&](int64_t x, int64_t y) {
    // grid = meshgrid(grid_w, grid_h, indexing="xy"): grid[0] is x, encoded first.
    sincos_1d(double(x), C / 2, corner.data());
    sincos_1d(double(y), C / 2, corner.data() + C / 2);
  };
  for (int64_t p = 0; p < P; ++p) {
    // Border padding: clip the coordinate, then bilinear over in-map corners.
    const float ix = std::clamp(xy[size_t(2 * p)], 0.f, float(W - 1)), iy = std::clamp(xy[size_t(2 * p + 1)], 0.f, float(H - 1));
    const int64_t x0 = int64_t(std::floor(ix)), y0 = int64_t(std::floor(iy));
    const float wx1 = ix - float(x0), wy1 = iy - float(y0);
    const float weights[4] = {(1 - wx1) * (1 - wy1), wx1 * (1 - wy1), (1 - wx1) * wy1, wx1 * wy1};
    const int64_t cx[4] = {x0, x0 + 1, x0, x0 + 1}, cy[4] = {y0, y0, y0 + 1, y0 + 1};
    for (int q = 0; q < 4; ++q) {
      if (cx[q] >= W || cy[q] >= H) continue;  // weight 0 at the clipped border
      embed_at(cx[q], cy[q]);
      for (int64_t c = 0; c < C; ++c) out[size_t(p * C + c)] += corner[size_t(c)] * weights[q];
    }
  }
  return out;
}

}  // namespace vge::model::track

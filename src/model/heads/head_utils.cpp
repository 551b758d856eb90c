#include "model/heads/head_utils.h"

#include <cmath>

namespace vge::model {

namespace {
// torch.linspace(start, end, steps) in fp32: start + i*step for the first half,
// end - (steps-1-i)*step for the second (ATen's symmetric formulation).
std::vector<float> linspace(float start, float end, int64_t steps) {
  std::vector<float> v(steps);
  if (steps == 1) {
    v[0] = start;
    return v;
  }
  const float step = (end - start) / float(steps - 1);
  const int64_t halfway = steps / 2;
  for (int64_t i = 0; i < steps; ++i) v[i] = i < halfway ? start + step * float(i) : end - step * float(steps - i - 1);
  return v;
}
}  // namespace

std::vector<float> create_uv_grid(int64_t width, int64_t height, double aspect_ratio) {
  const double diag = std::sqrt(aspect_ratio * aspect_ratio + 1.0);
  const double span_x = aspect_ratio / diag, span_y = 1.0 / diag;
  const double left_x = -span_x * double(width - 1) / double(width), right_x = span_x * double(width - 1) / double(width);
  const double top_y = -span_y * double(height - 1) / double(height), bottom_y = span_y * double(height - 1) / double(height);
  auto xs = linspace(float(left_x), float(right_x), width), ys = linspace(float(top_y), float(bottom_y), height);
  std::vector<float> uv(height * width * 2);
  for (int64_t y = 0; y < height; ++y)
    for (int64_t x = 0; x < width; ++x) {
      uv[(y * width + x) * 2 + 0] = xs[x];
      uv[(y * width + x) * 2 + 1] = ys[y];
    }
  return uv;
}

std::vector<float> uv_pos_embed(int64_t width, int64_t height, double aspect_ratio, int64_t dim, float ratio,
                                double omega_0) {
  const auto uv = create_uv_grid(width, height, aspect_ratio);
  const int64_t half = dim / 2, quarter = half / 2;
  std::vector<double> omega(quarter);
  for (int64_t d = 0; d < quarter; ++d) omega[d] = 1.0 / std::pow(omega_0, double(d) / (double(half) / 2.0));
  std::vector<float> out(height * width * dim);
  for (int64_t p = 0; p < height * width; ++p)
    for (int64_t axis = 0; axis < 2; ++axis) {
      const double pos = uv[p * 2 + axis];
      float* e = out.data() + p * dim + axis * half;
      for (int64_t d = 0; d < quarter; ++d) {
        const double a = pos * omega[d];
        e[d] = float(std::sin(a)) * ratio;
        e[quarter + d] = float(std::cos(a)) * ratio;
      }
    }
  return out;
}

}  // namespace vge::model

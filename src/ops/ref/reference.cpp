#include "ops/ref/reference.h"

#include <algorithm>
#include <cmath>

namespace vge::ref {

float gelu(float x) { return float(0.5 * double(x) * (1.0 + std::erf(double(x) / std::sqrt(2.0)))); }
float sigmoid(float x) { return float(1.0 / (1.0 + std::exp(-double(x)))); }

void linear(std::span<const float> x, std::span<const float> w, std::span<const float> bias,
            int64_t M, int64_t N, int64_t K, std::span<float> y, bool gelu_after) {
  for (int64_t m = 0; m < M; ++m)
    for (int64_t n = 0; n < N; ++n) {
      double s = bias.empty() ? 0.0 : bias[n];
      const float* xr = x.data() + m * K;
      const float* wr = w.data() + n * K;
      for (int64_t k = 0; k < K; ++k) s += double(xr[k]) * wr[k];
      y[m * N + n] = gelu_after ? gelu(float(s)) : float(s);
    }
}

void layer_norm(std::span<const float> x, std::span<const float> weight, std::span<const float> bias,
                int64_t rows, int64_t C, float eps, std::span<float> y) {
  for (int64_t r = 0; r < rows; ++r) {
    const float* xr = x.data() + r * C;
    double mean = 0, var = 0;
    for (int64_t c = 0; c < C; ++c) mean += xr[c];
    mean /= double(C);
    for (int64_t c = 0; c < C; ++c) var += (xr[c] - mean) * (xr[c] - mean);
    var /= double(C);
    const double rstd = 1.0 / std::sqrt(var + eps);
    for (int64_t c = 0; c < C; ++c) {
      double t = (xr[c] - mean) * rstd;
      if (!weight.empty()) t = t * weight[c] + bias[c];
      y[r * C + c] = float(t);
    }
  }
}

void softmax(std::span<const float> x, int64_t rows, int64_t C, float scale, std::span<float> y) {
  for (int64_t r = 0; r < rows; ++r) {
    const float* xr = x.data() + r * C;
    double m = -INFINITY;
    for (int64_t c = 0; c < C; ++c) m = std::max(m, double(xr[c]) * scale);
    double s = 0;
    for (int64_t c = 0; c < C; ++c) s += std::exp(double(xr[c]) * scale - m);
    for (int64_t c = 0; c < C; ++c) y[r * C + c] = float(std::exp(double(xr[c]) * scale - m) / s);
  }
}

void attention_qkv(std::span<const float> qkv, int64_t B, int64_t N, int64_t H, int64_t d, float scale,
                   std::span<float> o) {
  const int64_t C = H * d;
  std::vector<double> p(N);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t h = 0; h < H; ++h)
      for (int64_t i = 0; i < N; ++i) {
        const float* q = qkv.data() + (b * N + i) * 3 * C + h * d;
        double m = -INFINITY;
        for (int64_t j = 0; j < N; ++j) {
          const float* k = qkv.data() + (b * N + j) * 3 * C + C + h * d;
          double s = 0;
          for (int64_t e = 0; e < d; ++e) s += double(q[e]) * k[e];
          p[j] = s * scale;
          m = std::max(m, p[j]);
        }
        double sum = 0;
        for (int64_t j = 0; j < N; ++j) sum += (p[j] = std::exp(p[j] - m));
        for (int64_t e = 0; e < d; ++e) {
          double acc = 0;
          for (int64_t j = 0; j < N; ++j) acc += p[j] * qkv[(b * N + j) * 3 * C + 2 * C + h * d + e];
          o[(b * N + i) * C + h * d + e] = float(acc / sum);
        }
      }
}

}  // namespace vge::ref

#include "ops/ref/reference.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace vge::ref {

float gelu(float x) { return float(0.5 * double(x) * (1.0 + std::erf(double(x) / std::sqrt(2.0)))); }
float sigmoid(float x) { return float(1.0 / (1.0 + std::exp(-double(x)))); }

namespace {
// Row-major views of the flat spans (PyTorch's layout).
using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowF = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using RowD = Eigen::Array<double, 1, Eigen::Dynamic>;
}  // namespace

void linear(std::span<const float> x, std::span<const float> w, std::span<const float> bias,
            int64_t M, int64_t N, int64_t K, std::span<float> y, bool gelu_after) {
  const Eigen::Map<const MatF> X(x.data(), M, K), W(w.data(), N, K);
  Eigen::Map<MatF> Y(y.data(), M, N);
  const MatD Wd = W.cast<double>();
  // Blocks of rows bound the double copy of X (the split-binding test has M ≈ 33k, K = 1024).
  constexpr int64_t kRows = 1024;
  for (int64_t m0 = 0; m0 < M; m0 += kRows) {
    const int64_t rows = std::min(kRows, M - m0);
    MatD acc = X.middleRows(m0, rows).cast<double>() * Wd.transpose();
    if (!bias.empty()) acc.rowwise() += Eigen::Map<const RowF>(bias.data(), N).cast<double>();
    if (gelu_after)
      Y.middleRows(m0, rows) = acc.unaryExpr([](double v) { return gelu(float(v)); });
    else
      Y.middleRows(m0, rows) = acc.cast<float>();
  }
}

void layer_norm(std::span<const float> x, std::span<const float> weight, std::span<const float> bias,
                int64_t rows, int64_t C, float eps, std::span<float> y) {
  if (C == 0) return;
  const Eigen::Map<const MatF> X(x.data(), rows, C);
  Eigen::Map<MatF> Y(y.data(), rows, C);
  for (int64_t r = 0; r < rows; ++r) {
    const RowD row = X.row(r).cast<double>().array();
    const double mean = row.mean();
    const RowD centered = row - mean;
    const double var = centered.square().mean();  // biased, as nn.LayerNorm
    RowD t = centered / std::sqrt(var + double(eps));
    if (!weight.empty())
      t = t * Eigen::Map<const RowF>(weight.data(), C).cast<double>().array() +
          Eigen::Map<const RowF>(bias.data(), C).cast<double>().array();
    Y.row(r) = t.matrix().cast<float>();
  }
}

void softmax(std::span<const float> x, int64_t rows, int64_t C, float scale, std::span<float> y) {
  if (C == 0) return;
  const Eigen::Map<const MatF> X(x.data(), rows, C);
  Eigen::Map<MatF> Y(y.data(), rows, C);
  for (int64_t r = 0; r < rows; ++r) {
    const RowD z = X.row(r).cast<double>().array() * double(scale);
    const RowD e = (z - z.maxCoeff()).exp();  // max-subtracted: no overflow
    Y.row(r) = (e / e.sum()).matrix().cast<float>();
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

void adaln_modulate(std::span<const float> x, std::span<const float> mod, int64_t rows, int64_t C, float eps,
                    std::span<float> y) {
  std::vector<float> n(rows * C);
  layer_norm(x, {}, {}, rows, C, eps, n);
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < C; ++c) {
      const double shift = mod[r * 3 * C + c], scale = mod[r * 3 * C + C + c], gate = mod[r * 3 * C + 2 * C + c];
      y[r * C + c] = float(gate * (n[r * C + c] * (1.0 + scale) + shift) + x[r * C + c]);
    }
}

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

std::vector<float> nchw_to_nhwc(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W) {
  std::vector<float> y(x.size());
  for (int64_t f = 0; f < F; ++f)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t i = 0; i < H * W; ++i) y[(f * H * W + i) * C + c] = x[(f * C + c) * H * W + i];
  return y;
}

std::vector<float> nhwc_to_nchw(std::span<const float> x, int64_t F, int64_t H, int64_t W, int64_t C) {
  std::vector<float> y(x.size());
  for (int64_t f = 0; f < F; ++f)
    for (int64_t c = 0; c < C; ++c)
      for (int64_t i = 0; i < H * W; ++i) y[(f * C + c) * H * W + i] = x[(f * H * W + i) * C + c];
  return y;
}

// --- track head ---

std::vector<float> avg_pool2x2_nchw(std::span<const float> x, int64_t F, int64_t C, int64_t H, int64_t W) {
  const int64_t OH = H / 2, OW = W / 2;
  std::vector<float> y(size_t(F * C * OH * OW));
  for (int64_t fc = 0; fc < F * C; ++fc)
    for (int64_t oy = 0; oy < OH; ++oy)
      for (int64_t ox = 0; ox < OW; ++ox) {
        const float* p = x.data() + fc * H * W + 2 * oy * W + 2 * ox;
        y[(fc * OH + oy) * OW + ox] = (((p[0] + p[1]) + p[W]) + p[W + 1]) / 4.f;
      }
  return y;
}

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

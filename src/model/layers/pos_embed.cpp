#include "model/layers/pos_embed.h"

#include <algorithm>
#include <cmath>

#include "vggt_edge/error.h"

namespace vge::model {

namespace {

// ATen's aa_filter for bicubic (upsample aa kernel), a = -0.5.
float bicubic_aa_filter(float x) {
  constexpr float a = -0.5f;
  x = std::fabs(x);
  if (x < 1.0f) return ((a + 2.0f) * x - (a + 3.0f)) * x * x + 1.0f;
  if (x < 2.0f) return (((x - 5.0f) * x + 8.0f) * x - 4.0f) * a;
  return 0.0f;
}

struct Taps {
  int64_t first = 0;
  std::vector<float> w;
};

// _compute_indices_min_size_weights_aa: for output index i of a dimension in→out.
std::vector<Taps> aa_taps(int64_t in, int64_t out) {
  const float scale = float(in) / float(out);  // area_pixel_compute_scale, align_corners=False
  const float support = scale >= 1.0f ? 2.0f * scale : 2.0f;  // interp_size / 2 = 2 for bicubic
  const float invscale = scale >= 1.0f ? 1.0f / scale : 1.0f;
  std::vector<Taps> taps(out);
  for (int64_t i = 0; i < out; ++i) {
    const float center = scale * (float(i) + 0.5f);
    const int64_t xmin = std::max<int64_t>(int64_t(center - support + 0.5f), 0);
    const int64_t xsize = std::min<int64_t>(int64_t(center + support + 0.5f), in) - xmin;
    Taps& t = taps[i];
    t.first = xmin;
    float total = 0;
    for (int64_t j = 0; j < xsize; ++j) {
      const float w = bicubic_aa_filter((float(j + xmin) - center + 0.5f) * invscale);
      t.w.push_back(w);
      total += w;
    }
    if (total != 0.0f)
      for (auto& w : t.w) w /= total;
  }
  return taps;
}

}  // namespace

std::vector<float> resize_bicubic_antialias(const std::vector<float>& src, int64_t C, int64_t ih, int64_t iw,
                                            int64_t oh, int64_t ow) {
  std::vector<float> cur = src;
  int64_t h = ih, w = iw;
  if (ow != iw) {  // horizontal pass (the contiguous dimension) first
    auto taps = aa_taps(iw, ow);
    std::vector<float> next(C * h * ow);
    for (int64_t c = 0; c < C; ++c)
      for (int64_t y = 0; y < h; ++y)
        for (int64_t x = 0; x < ow; ++x) {
          const Taps& t = taps[x];
          float acc = cur[(c * h + y) * w + t.first] * t.w[0];
          for (size_t j = 1; j < t.w.size(); ++j) acc += cur[(c * h + y) * w + t.first + int64_t(j)] * t.w[j];
          next[(c * h + y) * ow + x] = acc;
        }
    cur.swap(next);
    w = ow;
  }
  if (oh != ih) {
    auto taps = aa_taps(ih, oh);
    std::vector<float> next(C * oh * w);
    for (int64_t c = 0; c < C; ++c)
      for (int64_t y = 0; y < oh; ++y)
        for (int64_t x = 0; x < w; ++x) {
          const Taps& t = taps[y];
          float acc = cur[(c * ih + t.first) * w + x] * t.w[0];
          for (size_t j = 1; j < t.w.size(); ++j) acc += cur[(c * ih + t.first + int64_t(j)) * w + x] * t.w[j];
          next[(c * oh + y) * w + x] = acc;
        }
    cur.swap(next);
  }
  return cur;
}

std::vector<float> interpolate_pos_encoding(const std::vector<float>& pos_embed, int64_t C, int64_t gh, int64_t gw,
                                            bool antialias) {
  const int64_t N = int64_t(pos_embed.size()) / C - 1;
  const int64_t M = int64_t(std::lround(std::sqrt(double(N))));
  if (M * M != N) throw Error("pos_embed: " + std::to_string(N) + " patch positions are not a square grid");
  if (gh * gw == N && gh == gw) return pos_embed;
  if (!antialias) throw Error("pos_embed: only the antialiased bicubic resize (interpolate_antialias=True) is implemented");
  // [M*M, C] row-major (row, col, channel) → channel-first [C, M, M].
  std::vector<float> grid(C * N);
  for (int64_t p = 0; p < N; ++p)
    for (int64_t c = 0; c < C; ++c) grid[c * N + p] = pos_embed[(1 + p) * C + c];
  auto resized = resize_bicubic_antialias(grid, C, M, M, gh, gw);
  std::vector<float> out((1 + gh * gw) * C);
  std::copy(pos_embed.begin(), pos_embed.begin() + C, out.begin());
  for (int64_t p = 0; p < gh * gw; ++p)
    for (int64_t c = 0; c < C; ++c) out[(1 + p) * C + c] = resized[c * gh * gw + p];
  return out;
}

}  // namespace vge::model

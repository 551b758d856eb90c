#include "model/layers/pos_embed.h"

#include <algorithm>
#include <cmath>
#include <functional>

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

namespace {
// One separable pass along a dimension of `n_in` elements spaced `stride` apart, for
// `lines` independent lines (each line's first element at line_base(i)).
template <class Base>
void aa_pass(const std::vector<float>& src, std::vector<float>& dst, int64_t n_in, int64_t n_out, int64_t lines,
             int64_t stride, Base line_base_in, Base line_base_out) {
  const auto taps = aa_taps(n_in, n_out);
  for (int64_t l = 0; l < lines; ++l)
    for (int64_t o = 0; o < n_out; ++o) {
      const Taps& t = taps[o];
      const int64_t in0 = line_base_in(l) + t.first * stride;
      float acc = src[in0] * t.w[0];
      for (size_t j = 1; j < t.w.size(); ++j) acc += src[in0 + int64_t(j) * stride] * t.w[j];
      dst[line_base_out(l) + o * stride] = acc;
    }
}
}  // namespace

std::vector<float> resize_bicubic_antialias(const std::vector<float>& src, int64_t C, int64_t ih, int64_t iw,
                                            int64_t oh, int64_t ow) {
  std::vector<float> cur = src;
  if (ow != iw) {  // horizontal pass (the contiguous dimension) first: lines are rows (c, y)
    std::vector<float> next(C * ih * ow);
    aa_pass(cur, next, iw, ow, C * ih, 1, std::function<int64_t(int64_t)>([&](int64_t l) { return l * iw; }),
            std::function<int64_t(int64_t)>([&](int64_t l) { return l * ow; }));
    cur.swap(next);
  }
  if (oh != ih) {  // vertical pass: lines are columns (c, x), elements ow apart
    std::vector<float> next(C * oh * ow);
    aa_pass(cur, next, ih, oh, C * ow, ow,
            std::function<int64_t(int64_t)>([&](int64_t l) { return (l / ow) * ih * ow + l % ow; }),
            std::function<int64_t(int64_t)>([&](int64_t l) { return (l / ow) * oh * ow + l % ow; }));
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

#include "io/pil_resize.h"

#include <algorithm>
#include <cmath>

namespace vge::io {

namespace {

constexpr int kPrecisionBits = 32 - 8 - 2;

double bicubic_filter(double x) {
  constexpr double a = -0.5;
  if (x < 0.0) x = -x;
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}

struct Coeffs {
  int ksize = 0;
  std::vector<int> xmin, xlen;
  std::vector<int32_t> k;  // fixed point, ksize per output
};

// precompute_coeffs + normalize_coeffs_8bpc of Resample.c (box = the whole input).
Coeffs precompute(int in_size, int out_size) {
  const double scale = double(in_size) / out_size;
  const double filterscale = std::max(scale, 1.0);
  const double support = 2.0 * filterscale;
  Coeffs c;
  c.ksize = int(std::ceil(support)) * 2 + 1;
  c.xmin.resize(out_size);
  c.xlen.resize(out_size);
  c.k.assign(size_t(out_size) * c.ksize, 0);
  std::vector<double> w(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = int(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = int(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      w[x] = bicubic_filter((x + xmin - center + 0.5) * ss);
      ww += w[x];
    }
    for (int x = 0; x < xmax; ++x) {
      const double v = ww != 0.0 ? w[x] / ww : w[x];
      c.k[size_t(xx) * c.ksize + x] = v < 0 ? int32_t(-0.5 + v * (1 << kPrecisionBits)) : int32_t(0.5 + v * (1 << kPrecisionBits));
    }
    c.xmin[xx] = xmin;
    c.xlen[xx] = xmax;
  }
  return c;
}

uint8_t clip8(int64_t v) {
  v >>= kPrecisionBits;
  return uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
}

}  // namespace

std::vector<uint8_t> pil_resize_bicubic(const std::vector<uint8_t>& rgb, int width, int height, int out_width,
                                        int out_height) {
  std::vector<uint8_t> cur = rgb;
  int w = width;
  if (out_width != width) {
    const Coeffs c = precompute(width, out_width);
    std::vector<uint8_t> next(size_t(height) * out_width * 3);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < out_width; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          int64_t ss = int64_t(1) << (kPrecisionBits - 1);
          const int32_t* k = &c.k[size_t(x) * c.ksize];
          for (int i = 0; i < c.xlen[x]; ++i) ss += int64_t(cur[(size_t(y) * w + c.xmin[x] + i) * 3 + ch]) * k[i];
          next[(size_t(y) * out_width + x) * 3 + ch] = clip8(ss);
        }
    cur.swap(next);
    w = out_width;
  }
  if (out_height != height) {
    const Coeffs c = precompute(height, out_height);
    std::vector<uint8_t> next(size_t(out_height) * w * 3);
    for (int y = 0; y < out_height; ++y) {
      const int32_t* k = &c.k[size_t(y) * c.ksize];
      for (int x = 0; x < w; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          int64_t ss = int64_t(1) << (kPrecisionBits - 1);
          for (int i = 0; i < c.xlen[y]; ++i) ss += int64_t(cur[(size_t(c.xmin[y] + i) * w + x) * 3 + ch]) * k[i];
          next[(size_t(y) * w + x) * 3 + ch] = clip8(ss);
        }
    }
    cur.swap(next);
  }
  return cur;
}

}  // namespace vge::io

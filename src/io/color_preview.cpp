#include "io/color_preview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vggt_edge/error.h"

namespace vge::io {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Text grows with the image so a legend stays legible on a phone frame and a 4K one alike.
double font_scale(int width) { return std::clamp(width / 1200.0, 0.35, 1.2); }

// The strip below the image: the colour bar, then one row of text with the low end's value
// at the left, the title (quantity and units) in the middle, the high end's at the right.
struct LegendLayout {
  double scale;
  int thickness, text_h, pad, bar_h;
  int height() const { return pad + bar_h + pad + text_h + pad; }
};

LegendLayout legend_layout(int width) {
  LegendLayout l;
  l.scale = font_scale(width);
  l.thickness = l.scale > 0.8 ? 2 : 1;
  int baseline = 0;
  l.text_h = cv::getTextSize("0g", kFont, l.scale, l.thickness, &baseline).height + baseline;
  l.pad = std::max(2, l.text_h / 4);
  l.bar_h = std::max(8, l.text_h * 2 / 3);
  return l;
}

std::string value_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Draws text with its left edge at x (anchor 0), centre (1) or right edge (2), baseline y,
// shrunk until it is at most max_width wide. Returns the width drawn.
int put_fitted(cv::Mat& img, const std::string& text, int x, int y, int max_width, const LegendLayout& l, int anchor) {
  double scale = l.scale;
  int baseline = 0;
  cv::Size size = cv::getTextSize(text, kFont, scale, l.thickness, &baseline);
  while (size.width > max_width && scale > 0.2) {
    scale *= 0.9;
    size = cv::getTextSize(text, kFont, scale, l.thickness, &baseline);
  }
  cv::putText(img, text, {x - anchor * size.width / 2, y}, kFont, scale, cv::Scalar(0, 0, 0), l.thickness, cv::LINE_AA);
  return size.width;
}

}  // namespace

ValueRange robust_range(const cv::Mat& values, double lo_percent, double hi_percent) {
  std::vector<float> v;
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (std::isfinite(values.at<float>(y, x))) v.push_back(values.at<float>(y, x));
  if (v.empty()) return {0, 1};
  auto at = [&](double pct) {
    const size_t k = std::min(v.size() - 1, size_t(std::floor(pct / 100.0 * double(v.size() - 1) + 0.5)));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return double(v[k]);
  };
  ValueRange r{at(lo_percent), at(hi_percent)};
  if (!(r.hi > r.lo)) {
    const double half = std::max(std::abs(r.lo) * 1e-3, 1e-6);
    r = {r.lo - half, r.lo + half};
  }
  return r;
}

int preview_legend_height(int width) { return legend_layout(width).height(); }

cv::Vec3b colormap_colour(int colormap, double fraction) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(std::clamp(std::lround(fraction * 255.0), 0L, 255L))), out;
  cv::applyColorMap(one, out, colormap);
  return out.at<cv::Vec3b>(0, 0);
}

cv::Mat render_preview(const cv::Mat& values, ValueRange range, int colormap, const std::string& title) {
  if (values.empty() || values.type() != CV_32FC1) throw Error("preview: values must be a non-empty float32 map");
  const int W = values.cols, H = values.rows;
  cv::Mat index(H, W, CV_8UC1), valid(H, W, CV_8UC1);
  const double span = range.hi - range.lo;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float v = values.at<float>(y, x);
      valid.at<uint8_t>(y, x) = std::isfinite(v) ? 255 : 0;
      const double f = std::isfinite(v) ? std::clamp((v - range.lo) / span, 0.0, 1.0) : 0.0;
      index.at<uint8_t>(y, x) = uint8_t(std::lround(f * 255.0));
    }
  cv::Mat coloured;
  cv::applyColorMap(index, coloured, colormap);
  coloured.setTo(cv::Scalar(0, 0, 0), valid == 0);

  const LegendLayout l = legend_layout(W);
  cv::Mat out(H + l.height(), W, CV_8UC3, cv::Scalar(255, 255, 255));
  coloured.copyTo(out(cv::Rect(0, 0, W, H)));
  // The bar spans the full width: column x shows the value at fraction x / (W - 1).
  cv::Mat ramp(1, W, CV_8UC1), bar;
  for (int x = 0; x < W; ++x) ramp.at<uint8_t>(0, x) = uint8_t(std::lround(255.0 * x / std::max(1, W - 1)));
  cv::applyColorMap(ramp, bar, colormap);
  const int bar_y = H + l.pad;
  cv::resize(bar, out(cv::Rect(0, bar_y, W, l.bar_h)), {W, l.bar_h}, 0, 0, cv::INTER_NEAREST);
  const int text_y = bar_y + l.bar_h + l.pad + l.text_h * 3 / 4;
  const int lo_w = put_fitted(out, value_label(range.lo), l.pad, text_y, W / 4, l, 0);
  const int hi_w = put_fitted(out, value_label(range.hi), W - l.pad, text_y, W / 4, l, 2);
  put_fitted(out, title, W / 2, text_y, W - 2 * std::max(lo_w, hi_w) - 6 * l.pad, l, 1);
  return out;
}

}  // namespace vge::io

#include "select/weightfree_embedder.h"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "vggt_edge/error.h"

namespace vge::select {

namespace {

// Below this norm a half is float noise of resizing a flat frame, not content (one grey
// level, 1/255, over a single pixel already gives a norm of 0.004): it stays zero.
constexpr double kMinNorm = 1e-3;
// Gradient magnitudes below this are resampling noise (a one-grey-level step gives >= 0.004).
constexpr float kMinGradient = 1e-4f;

// Scales v[0..n) to length `weight`; leaves a (near-)zero vector at zero (a flat image).
void l2_normalise(float* v, int n, float weight) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += double(v[i]) * v[i];
  const double norm = std::sqrt(s);
  const float f = norm > kMinNorm ? float(weight / norm) : 0.f;
  for (int i = 0; i < n; ++i) v[i] *= f;
}

cv::Mat to_gray_float(const cv::Mat& bgr) {
  if (bgr.empty()) throw Error("weight-free embedder: empty frame");
  if (bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1))
    throw Error("weight-free embedder: expected an 8-bit BGR or grayscale frame");
  cv::Mat gray, f;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  gray.convertTo(f, CV_32F, 1.0 / 255.0);
  return f;
}

void thumbnail(const cv::Mat& gray, float* out) {
  cv::Mat t;
  cv::resize(gray, t, {WeightFreeEmbedder::kThumb, WeightFreeEmbedder::kThumb}, 0, 0, cv::INTER_AREA);
  const int n = WeightFreeEmbedder::kThumb * WeightFreeEmbedder::kThumb;
  const double mean = cv::mean(t)[0];
  for (int y = 0, i = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x, ++i) out[i] = float(t.at<float>(y, x) - mean);
  l2_normalise(out, n, float(std::sqrt(0.5)));
}

void orientation_histogram(const cv::Mat& gray, float* out) {
  constexpr int side = WeightFreeEmbedder::kHogSide, cells = WeightFreeEmbedder::kCells,
                bins = WeightFreeEmbedder::kBins, cell = side / cells;
  cv::Mat g, gx, gy;
  cv::resize(gray, g, {side, side}, 0, 0, cv::INTER_AREA);
  cv::Sobel(g, gx, CV_32F, 1, 0, 3);
  cv::Sobel(g, gy, CV_32F, 0, 1, 3);
  std::fill(out, out + cells * cells * bins, 0.f);
  constexpr double bin_width = std::numbers::pi / bins;
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      const float dx = gx.at<float>(y, x), dy = gy.at<float>(y, x);
      const float mag = std::sqrt(dx * dx + dy * dy);
      if (mag < kMinGradient) continue;
      double theta = std::atan2(double(dy), double(dx));  // (-pi, pi]
      if (theta < 0) theta += std::numbers::pi;           // unsigned: [0, pi]
      // Bin centres at (b + 0.5) * width; split the vote between the two nearest (cyclic).
      const double pos = theta / bin_width - 0.5;
      const int b0 = int(std::floor(pos));
      const double frac = pos - b0;
      float* h = out + ((y / cell) * cells + x / cell) * bins;
      h[(b0 + bins) % bins] += float(mag * (1.0 - frac));
      h[(b0 + 1 + bins) % bins] += float(mag * frac);
    }
  }
  l2_normalise(out, cells * cells * bins, float(std::sqrt(0.5)));
}

}  // namespace

void WeightFreeEmbedder::embed_one(const cv::Mat& bgr, float* out) {
  const cv::Mat gray = to_gray_float(bgr);
  thumbnail(gray, out);
  orientation_histogram(gray, out + kThumb * kThumb);
}

void WeightFreeEmbedder::embed(std::span<const cv::Mat> frames, std::span<float> out) {
  if (out.size() != frames.size() * size_t(kDim))
    throw Error("weight-free embedder: output holds " + std::to_string(out.size()) + " floats, expected " +
                std::to_string(frames.size() * size_t(kDim)));
  for (size_t i = 0; i < frames.size(); ++i) embed_one(frames[i], out.data() + i * kDim);
}

}  // namespace vge::select

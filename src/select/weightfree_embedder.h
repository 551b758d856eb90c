#pragma once
// A weight-free frame embedding, so selection works without any checkpoint:
//   1. the frame in grayscale, resized (whole frame, aspect ignored) to 16x16 by area
//      averaging, minus its mean, L2-normalised: coarse layout, invariant to brightness
//      and contrast;
//   2. a gradient-orientation histogram (HOG-like): grayscale resized to 64x64, 3x3 Sobel
//      gradients, unsigned orientation in 9 bins over [0, pi) with linear interpolation
//      between neighbouring bins, magnitude-weighted, per cell of a 4x4 grid; all 144
//      values L2-normalised together: edge structure, robust to small shifts.
// The two halves are weighted by sqrt(1/2) each, so the vector has unit length (a flat
// half stays zero) and ||a - b||² = (||thumb_a - thumb_b||² + ||hog_a - hog_b||²) / 2.
// D = 256 + 144 = 400. Any frame size works; colour is not used.
#include "select/embedder.h"

namespace vge::select {

class WeightFreeEmbedder final : public Embedder {
 public:
  static constexpr int kThumb = 16;      // thumbnail side
  static constexpr int kHogSide = 64;    // gradient image side
  static constexpr int kCells = 4;       // cells per side
  static constexpr int kBins = 9;        // orientation bins over [0, pi)
  static constexpr int64_t kDim = kThumb * kThumb + kCells * kCells * kBins;

  std::string name() const override { return "weightfree-thumb16-hog4x4x9-v1"; }
  int64_t dim() const override { return kDim; }
  int64_t batch_size() const override { return 16; }
  void embed(std::span<const cv::Mat> frames, std::span<float> out) override;

  // One frame into out[kDim] (exposed for tests).
  static void embed_one(const cv::Mat& bgr, float* out);
};

}  // namespace vge::select

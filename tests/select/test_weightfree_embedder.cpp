// The weight-free embedding: unit length, D = 400, invariant to brightness/contrast
// and to resolution, distinct for different content, defined for flat frames.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "select/embedder.h"
#include "select/weightfree_embedder.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

using select::WeightFreeEmbedder;

std::vector<float> embed(const cv::Mat& m) {
  std::vector<float> v(WeightFreeEmbedder::kDim);
  WeightFreeEmbedder::embed_one(m, v.data());
  return v;
}

double l2(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double(a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

cv::Mat noise_image(int w, int h, uint32_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, {0, 0}, w / 40.0);  // structure at several scales, not pixel noise
  cv::normalize(m, m, 0, 255, cv::NORM_MINMAX);  // full contrast, like a photograph
  return m;
}

TEST(SelectWeightFreeEmbedder, UnitLengthAndDimension) {
  select::EmbedderOptions none;
  auto emb = select::make_embedder(none);
  EXPECT_EQ(emb->dim(), 400);
  EXPECT_EQ(emb->name(), "weightfree-thumb16-hog4x4x9-v1");
  const std::vector<cv::Mat> frames{noise_image(320, 240, 1), noise_image(77, 131, 2)};  // mixed sizes
  std::vector<float> out(2 * 400);
  emb->embed(frames, out);
  for (int f = 0; f < 2; ++f) {
    double s = 0;
    for (int i = 0; i < 400; ++i) s += double(out[size_t(f * 400 + i)]) * out[size_t(f * 400 + i)];
    EXPECT_NEAR(s, 1.0, 1e-5) << "frame " << f;
  }
  std::vector<float> wrong(10);
  EXPECT_THROW(emb->embed(frames, wrong), Error);
}

TEST(SelectWeightFreeEmbedder, InvariantToBrightnessContrastAndResolution) {
  for (uint32_t s = 0; s < 8; ++s) {
    const cv::Mat a = noise_image(320, 240, test_seed() + s);
    cv::Mat dimmer, smaller;
    a.convertTo(dimmer, -1, 0.6, 30);  // contrast x0.6, brightness +30 (only 8-bit rounding differs)
    cv::resize(a, smaller, {160, 120}, 0, 0, cv::INTER_AREA);
    const auto ea = embed(a);
    const double d_other = l2(ea, embed(noise_image(320, 240, test_seed() + s + 100)));
    const double d_dim = l2(ea, embed(dimmer)), d_small = l2(ea, embed(smaller));
    RecordProperty("ratios_" + std::to_string(s), std::to_string(d_dim / d_other) + " " + std::to_string(d_small / d_other));
    EXPECT_LT(d_dim, 0.1 * d_other) << "seed offset " << s;
    EXPECT_LT(d_small, 0.2 * d_other) << "seed offset " << s;
    EXPECT_GT(d_other, 0.5) << "different content, different embedding";
  }
}

TEST(SelectWeightFreeEmbedder, ShiftIsCloserThanOtherContent) {
  const cv::Mat big = noise_image(400, 300, test_seed());
  const cv::Mat a = big(cv::Rect(0, 0, 320, 240)).clone(), shifted = big(cv::Rect(12, 8, 320, 240)).clone();
  const auto ea = embed(a);
  EXPECT_LT(l2(ea, embed(shifted)), l2(ea, embed(noise_image(320, 240, test_seed() + 7))));
}

TEST(SelectWeightFreeEmbedder, FlatAndGrayFramesAreFinite) {
  const cv::Mat flat(50, 60, CV_8UC3, cv::Scalar(90, 90, 90));
  for (float v : embed(flat)) ASSERT_EQ(v, 0.f) << "a flat frame has no layout and no edges";
  cv::Mat gray;
  const cv::Mat colour = noise_image(64, 48, 3);
  cv::cvtColor(colour, gray, cv::COLOR_BGR2GRAY);
  EXPECT_LT(l2(embed(gray), embed(colour)), 1e-5) << "colour is not used: gray input embeds the same";
  EXPECT_THROW(embed(cv::Mat()), Error);
}

TEST(SelectEmbedder, MissingCheckpointIsNamed) {
  select::EmbedderOptions o;
  o.weights = "vggt_1b.safetensors";
  try {
    select::make_embedder(o);
    FAIL() << "a checkpoint that does not exist must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vggt_1b.safetensors"), std::string::npos) << e.what();
  }
  o.resolution = 200;
  EXPECT_THROW(select::make_embedder(o), Error);
  EXPECT_EQ(select::parse_pooling("mean"), select::Pooling::MeanPatch);
  EXPECT_THROW(select::parse_pooling("max"), Error);
}

}  // namespace
}  // namespace vge::test

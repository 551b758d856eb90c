// Colour previews: size (image + legend strip), the colour map applied between the range's
// ends, black where there is no value, the legend's colour bar, and PNG text chunks that
// carry the metadata (and the depth PNG's units).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/eval_test_util.h"
#include "io/color_preview.h"
#include "io/depth_export.h"
#include "io/png_text.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

int colour_distance(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

// A left-to-right ramp 1..3 with a NaN hole, 97x31 (odd sizes).
cv::Mat ramp() {
  cv::Mat v(31, 97, CV_32FC1);
  for (int y = 0; y < v.rows; ++y)
    for (int x = 0; x < v.cols; ++x) v.at<float>(y, x) = 1.0f + 2.0f * float(x) / float(v.cols - 1);
  v(cv::Rect(40, 10, 5, 5)).setTo(std::numeric_limits<float>::quiet_NaN());
  return v;
}

TEST(EvalIoPreview, ImageAboveALegendWithTheColourBar) {
  const cv::Mat v = ramp();
  const cv::Mat p = io::render_preview(v, {1.0, 3.0}, cv::COLORMAP_TURBO, "depth (up to scale)");
  const int legend = io::preview_legend_height(v.cols);
  EXPECT_GE(legend, 20);
  ASSERT_EQ(p.type(), CV_8UC3);
  ASSERT_EQ(p.cols, 97);
  ASSERT_EQ(p.rows, 31 + legend);
  // The image: the colour map's ends at the range's ends, black in the hole.
  EXPECT_LE(colour_distance(p.at<cv::Vec3b>(5, 0), io::colormap_colour(cv::COLORMAP_TURBO, 0.0)), 1);
  EXPECT_LE(colour_distance(p.at<cv::Vec3b>(5, 96), io::colormap_colour(cv::COLORMAP_TURBO, 1.0)), 1);
  EXPECT_EQ(p.at<cv::Vec3b>(12, 42), cv::Vec3b(0, 0, 0));
  // The legend: some row holds the whole bar, from the first colour to the last.
  int bar_rows = 0;
  for (int y = 31; y < p.rows; ++y)
    if (colour_distance(p.at<cv::Vec3b>(y, 0), io::colormap_colour(cv::COLORMAP_TURBO, 0.0)) <= 1 &&
        colour_distance(p.at<cv::Vec3b>(y, 96), io::colormap_colour(cv::COLORMAP_TURBO, 1.0)) <= 1 &&
        colour_distance(p.at<cv::Vec3b>(y, 48), io::colormap_colour(cv::COLORMAP_TURBO, 0.5)) <= 3)
      ++bar_rows;
  EXPECT_GE(bar_rows, 8);
  // ... and dark text (labels) on its white background.
  int dark = 0;
  for (int y = 31; y < p.rows; ++y)
    for (int x = 0; x < p.cols; ++x) dark += p.at<cv::Vec3b>(y, x)[0] < 80 && p.at<cv::Vec3b>(y, x)[1] < 80;
  EXPECT_GT(dark, 30);
}

TEST(EvalIoPreview, RobustRangeIgnoresOutliersAndNonFinite) {
  cv::Mat v(10, 10, CV_32FC1);
  for (int i = 0; i < 100; ++i) v.at<float>(i / 10, i % 10) = float(i);
  v.at<float>(0, 0) = -1e9f;
  v.at<float>(9, 9) = std::numeric_limits<float>::infinity();
  const auto r = io::robust_range(v, 2, 98);
  EXPECT_NEAR(r.lo, 2, 1);
  EXPECT_NEAR(r.hi, 97, 1);
  const auto flat = io::robust_range(cv::Mat(3, 3, CV_32FC1, cv::Scalar(2.0)));
  EXPECT_LT(flat.lo, 2.0);
  EXPECT_GT(flat.hi, 2.0);
}

TEST(EvalIoPreview, PngTextChunksRoundTrip) {
  TempDir dir;
  const cv::Mat img(5, 7, CV_8UC3, cv::Scalar(1, 2, 3));
  io::write_png_with_text(dir / "p.png", img, {{"units", "up to scale"}, {"range_min", "0.5"}});
  const auto text = io::read_png_text(dir / "p.png");
  EXPECT_EQ(text.at("units"), "up to scale");
  EXPECT_EQ(text.at("range_min"), "0.5");
  const cv::Mat back = cv::imread((dir / "p.png").string());
  EXPECT_EQ(back.size(), img.size());
  EXPECT_THROW(io::write_png_with_text(dir / "q.png", img, {{"", "x"}}), Error);
}

TEST(EvalIoPreview, DepthPngSaysItsUnits) {
  TempDir dir;
  const cv::Mat d(2, 3, CV_32FC1, cv::Scalar(1.25));
  io::write_depth_png16(dir / "d.png", d, "up to scale");
  const auto text = io::read_png_text(dir / "d.png");
  EXPECT_EQ(text.at("depth_scale"), "1000");
  EXPECT_EQ(text.at("depth_units"), "up to scale");
  EXPECT_FLOAT_EQ(io::read_depth_png(dir / "d.png").at<float>(1, 2), 1.25f);
  io::write_depth_png_mm(dir / "m.png", d);
  EXPECT_EQ(io::read_png_text(dir / "m.png").at("depth_units"), "metres");
}

}  // namespace
}  // namespace vge::test

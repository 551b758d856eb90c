// Chart rendering: tick placement and labels, and that the figures draw what
// they are given where they should (colours inside the plot area, equal aspect).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/plot_canvas.h"
#include "eval/plots.h"
#include "eval_test_util.h"

namespace vge::test {
namespace {

void expect_ticks(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << i;
}

TEST(EvalPlotTicks, NiceSteps) {
  expect_ticks(eval::nice_ticks(0, 1, 5), {0, 0.2, 0.4, 0.6, 0.8, 1});
  expect_ticks(eval::nice_ticks(-3.7, 12.2, 4), {0, 5, 10});
  expect_ticks(eval::nice_ticks(-0.013, 0.021, 4), {-0.01, 0, 0.01, 0.02});
  const auto t = eval::nice_ticks(4.5, 30.5, 5);
  EXPECT_EQ(t.front(), 5);
  EXPECT_EQ(t.back(), 30);
  EXPECT_EQ(t.size(), 6u);
}

TEST(EvalPlotTicks, LabelsUseTheStepsDecimals) {
  EXPECT_EQ(eval::tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(eval::tick_label(10, 5), "10");
  EXPECT_EQ(eval::tick_label(-1.5, 0.5), "-1.5");
  EXPECT_EQ(eval::tick_label(3 * 0.2, 0.2), "0.6");
}

// Bounding box of the pixels close to one colour (anti-aliased lines blend into white).
cv::Rect colour_box(const cv::Mat& img, const cv::Scalar& c) {
  cv::Mat mask;
  cv::inRange(img, c - cv::Scalar(40, 40, 40), c + cv::Scalar(40, 40, 40), mask);
  return cv::boundingRect(mask);
}

TEST(EvalPlotChart, EqualAspectDrawsACircleRound) {
  // Unlabelled: a legend sample line in the same colour would widen the box.
  eval::PlotSeries circle{"", {}, {}, {}, cv::Scalar(0, 0, 255), eval::PlotSeries::Style::line, 1};
  for (int i = 0; i <= 360; ++i) {
    circle.x.push_back(std::cos(i * M_PI / 180));
    circle.y.push_back(std::sin(i * M_PI / 180));
  }
  eval::ChartSpec spec;
  spec.title = "circle";
  spec.equal_aspect = true;
  const cv::Mat img = eval::render_chart(spec, {circle});
  EXPECT_EQ(img.cols, spec.width);
  EXPECT_EQ(img.rows, spec.height);
  const cv::Rect box = colour_box(img, circle.colour);
  EXPECT_NEAR(double(box.width) / box.height, 1.0, 0.03) << box;
}

TEST(EvalPlotChart, SeriesStayInsideThePlotArea) {
  eval::PlotSeries a{"a", {0, 1, 2}, {0, 10, 5}, {1, 1, 1}, eval::palette(0), eval::PlotSeries::Style::line_markers, 2};
  eval::PlotSeries b{"b", {0, 2}, {3, 3}, {}, eval::palette(1), eval::PlotSeries::Style::line, 2};
  eval::ChartSpec spec;
  spec.title = "t";
  spec.x_label = "x";
  spec.y_label = "y";
  const cv::Mat img = eval::render_chart(spec, {a, b});
  for (const auto* s : {&a, &b}) {
    const cv::Rect box = colour_box(img, s->colour);
    ASSERT_GT(box.area(), 0) << s->label;
    EXPECT_GE(box.x, 95 - 1);  // left margin of the plot area (tick labels live there)
    EXPECT_LE(box.br().x, spec.width - 30 + 1);
  }
}

TEST(EvalPlotChart, NoFinitePointIsAnError) {
  eval::PlotSeries nan{"nan", {NAN}, {1}, {}, eval::palette(0), eval::PlotSeries::Style::line, 1};
  expect_error_containing([&] { eval::render_chart({}, {nan}); }, "no finite points");
}

TEST(EvalPlotFigures, TrajectoryAndSweepPngsAreWritten) {
  TempDir dir;
  std::vector<Eigen::Vector3d> gt, est;
  for (int i = 0; i < 50; ++i) {
    gt.emplace_back(std::cos(i * 0.1), std::sin(i * 0.1), 0);
    est.emplace_back(std::cos(i * 0.1) + 0.02, std::sin(i * 0.1) - 0.01, 0);
  }
  eval::plot_trajectory_xy(dir / "traj.png", gt, est, "trajectory");
  eval::plot_metric_vs_frames(dir / "sweep.png",
                              {{"uniform", {5, 10, 20}, {0.5, 0.3, 0.2}, {0, 0, 0}},
                               {"random", {5, 10, 20}, {0.6, 0.4, 0.25}, {0.1, 0.05, 0.02}}},
                              "sweep", "covering radius");
  for (const char* f : {"traj.png", "sweep.png"}) {
    const cv::Mat img = cv::imread((dir / f).string());
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.cols, 960);
    EXPECT_GT(colour_box(img, eval::palette(0)).area(), 1000) << f;  // the estimate / first strategy is drawn
  }
  expect_error_containing([&] { eval::plot_trajectory_xy(dir / "x.png", gt, {}, "t"); }, "associated");
}

}  // namespace
}  // namespace vge::test

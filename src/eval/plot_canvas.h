#pragma once
// A small line-chart renderer on OpenCV: axes with "nice" ticks, tick labels,
// axis labels, a title and a legend, so the evaluation figures need no Python.
// Charts are drawn at a fixed pixel size and saved as PNG (atomically).
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vge::eval {

struct PlotSeries {
  enum class Style {
    line,          // polyline through the points
    line_markers,  // polyline plus a marker at each point
    markers,       // markers only
    segments,      // points taken in pairs (0-1, 2-3, ...), each pair a thin separate segment
  };
  std::string label;              // empty: not in the legend
  std::vector<double> x, y;
  std::vector<double> y_err;      // empty, or +/- per point, drawn as error bars
  cv::Scalar colour{0, 0, 0};     // BGR
  Style style = Style::line;
  int thickness = 2;
};

struct ChartSpec {
  std::string title, x_label, y_label;
  int width = 960, height = 720;
  bool equal_aspect = false;      // one unit is as long on both axes (trajectories)
  bool y_from_zero = false;       // include y = 0 (metrics that are >= 0)
  bool integer_x_ticks = false;   // e.g. numbers of frames
  std::vector<double> x_ticks;    // explicit x ticks (e.g. the subset sizes swept); empty: automatic
  bool legend_above = false;      // one legend row under the title instead of a box in a corner
};

// Distinct, colour-blind-friendly colours (Okabe-Ito order), BGR.
cv::Scalar palette(size_t i);

// Ticks at multiples of 1, 2 or 5 x 10^k covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);
// A tick label with as many decimals as the tick step needs ("0.25", "10", "-1.5").
std::string tick_label(double value, double step);

// EvalError when no series has a finite point.
cv::Mat render_chart(const ChartSpec& spec, const std::vector<PlotSeries>& series);

// PNG, written atomically (io/atomic_file.h).
void save_png(const std::filesystem::path& file, const cv::Mat& image, bool overwrite = false);

}  // namespace vge::eval

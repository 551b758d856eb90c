#include "eval/plots.h"

#include <algorithm>

#include "eval/plot_canvas.h"
#include "eval/umeyama.h"

namespace vge::eval {

void plot_trajectory_xy(const std::filesystem::path& png, const std::vector<Eigen::Vector3d>& gt,
                        const std::vector<Eigen::Vector3d>& est_aligned, const std::string& title,
                        const std::string& unit, bool overwrite) {
  if (gt.size() != est_aligned.size()) throw EvalError("trajectory plot needs associated positions");
  // Markers show where the frames are; on long trajectories they would only blot the line.
  const auto style = gt.size() <= 200 ? PlotSeries::Style::line_markers : PlotSeries::Style::line;
  PlotSeries g{"ground truth", {}, {}, {}, cv::Scalar(60, 60, 60), style, 2};
  PlotSeries e{"estimate (aligned)", {}, {}, {}, palette(0), style, 2};
  PlotSeries err{"error", {}, {}, {}, cv::Scalar(120, 120, 235), PlotSeries::Style::segments, 1};
  for (size_t i = 0; i < gt.size(); ++i) {
    g.x.push_back(gt[i].x());
    g.y.push_back(gt[i].y());
    e.x.push_back(est_aligned[i].x());
    e.y.push_back(est_aligned[i].y());
    err.x.insert(err.x.end(), {gt[i].x(), est_aligned[i].x()});
    err.y.insert(err.y.end(), {gt[i].y(), est_aligned[i].y()});
  }
  ChartSpec spec;
  spec.title = title;
  spec.x_label = "x [" + unit + "]";
  spec.y_label = "y [" + unit + "]";
  spec.equal_aspect = true;
  spec.legend_above = true;  // a trajectory fills its plot: no corner is free
  save_png(png, render_chart(spec, {err, g, e}), overwrite);
}

void plot_metric_vs_frames(const std::filesystem::path& png, const std::vector<StrategyCurve>& curves,
                           const std::string& title, const std::string& metric_label, bool overwrite) {
  std::vector<PlotSeries> series;
  for (size_t i = 0; i < curves.size(); ++i) {
    const auto& c = curves[i];
    series.push_back({c.strategy, c.frames, c.mean, c.std, palette(i), PlotSeries::Style::line_markers, 2});
  }
  ChartSpec spec;
  spec.title = title;
  spec.x_label = "number of frames";
  spec.y_label = metric_label;
  spec.y_from_zero = true;
  spec.integer_x_ticks = true;
  for (const auto& c : curves)  // a tick at every size swept
    for (double f : c.frames)
      if (std::find(spec.x_ticks.begin(), spec.x_ticks.end(), f) == spec.x_ticks.end()) spec.x_ticks.push_back(f);
  std::sort(spec.x_ticks.begin(), spec.x_ticks.end());
  save_png(png, render_chart(spec, series), overwrite);
}

}  // namespace vge::eval

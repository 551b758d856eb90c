#include "eval/plot_canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/umeyama.h"
#include "io/atomic_file.h"

namespace vge::eval {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFont = 0.5, kLabelFont = 0.6, kTitleFont = 0.75;
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kWhite(255, 255, 255);
// Room for tick labels and axis labels around the plot area.
constexpr int kLeft = 95, kRight = 30, kTop = 55, kBottom = 75;

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  // A flat range gets some height; every range gets a 5 % margin so points are not on the frame.
  void pad() {
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(lo))) {
      const double h = lo == 0 ? 1.0 : 0.5 * std::abs(lo);
      lo -= h;
      hi += h;
    }
    const double m = 0.05 * (hi - lo);
    lo -= m;
    hi += m;
  }
};

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour, int thick = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thick, cv::LINE_AA);
}

cv::Size text_size(const std::string& s, double scale, int thick = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thick, &base);
}

// Vertical text, reading bottom to top, centred on `centre`.
void vertical_text(cv::Mat& img, const std::string& s, cv::Point centre, double scale) {
  const cv::Size sz = text_size(s, scale);
  cv::Mat tile(sz.height + 10, sz.width + 4, CV_8UC3, kWhite);
  text(tile, s, {2, sz.height + 3}, scale, kInk);
  cv::rotate(tile, tile, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect dst(centre.x - tile.cols / 2, centre.y - tile.rows / 2, tile.cols, tile.rows);
  const cv::Rect clipped = dst & cv::Rect(0, 0, img.cols, img.rows);
  tile(cv::Rect(clipped.x - dst.x, clipped.y - dst.y, clipped.width, clipped.height)).copyTo(img(clipped));
}

void marker(cv::Mat& img, cv::Point p, const cv::Scalar& c) { cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA); }

}  // namespace

cv::Scalar palette(size_t i) {
  static const cv::Scalar colours[] = {
      {178, 114, 0},   // blue
      {0, 94, 213},    // vermillion
      {115, 158, 0},   // bluish green
      {167, 121, 204}, // reddish purple
      {0, 159, 230},   // orange
      {233, 180, 86},  // sky blue
      {66, 228, 240},  // yellow
      {0, 0, 0},       // black
  };
  return colours[i % (sizeof colours / sizeof colours[0])];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  // Of the 1-2-5 steps around the raw one, the one giving the closest tick count.
  double step = mag, best = std::numeric_limits<double>::infinity();
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double miss = std::abs((hi - lo) / (m * mag) - std::max(1, target));
    if (miss < best) {
      best = miss;
      step = m * mag;
    }
  }
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  for (int i = 0;; ++i) {  // multiples of the step, not a running sum: no drift
    const double t = (first + i) * step;
    if (t > hi + 1e-9 * step) break;
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  int decimals = 0;
  while (decimals < 8 && std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) >
                             1e-6 * std::pow(10.0, decimals))
    ++decimals;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

cv::Mat render_chart(const ChartSpec& spec, const std::vector<PlotSeries>& series) {
  Range xr, yr;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.add(s.x[i]);
      const double e = i < s.y_err.size() && std::isfinite(s.y_err[i]) ? s.y_err[i] : 0.0;
      yr.add(s.y[i] - e);
      yr.add(s.y[i] + e);
    }
  if (!xr.valid() || !yr.valid()) throw EvalError("plot '" + spec.title + "': no finite points to draw");
  if (spec.y_from_zero) yr.add(0);
  xr.pad();
  yr.pad();
  if (spec.y_from_zero && yr.lo < 0 && yr.hi > 0) yr.lo = 0;

  cv::Mat img(spec.height, spec.width, CV_8UC3, kWhite);
  const int top = kTop + (spec.legend_above ? 28 : 0);
  const cv::Rect area(kLeft, top, spec.width - kLeft - kRight, spec.height - top - kBottom);
  if (spec.equal_aspect) {  // widen the tighter axis so one unit has one length
    const double px = std::min(area.width / (xr.hi - xr.lo), area.height / (yr.hi - yr.lo));
    const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
    xr = {cx - 0.5 * area.width / px, cx + 0.5 * area.width / px};
    yr = {cy - 0.5 * area.height / px, cy + 0.5 * area.height / px};
  }
  const auto to_px = [&](double x, double y) {
    return cv::Point(int(std::lround(area.x + (x - xr.lo) / (xr.hi - xr.lo) * area.width)),
                     int(std::lround(area.y + area.height - (y - yr.lo) / (yr.hi - yr.lo) * area.height)));
  };

  // Grid, ticks and their labels.
  auto xt = nice_ticks(xr.lo, xr.hi, std::max(2, area.width / 110));
  if (spec.integer_x_ticks) {
    std::vector<double> ints;
    for (double t : xt)
      if (std::abs(t - std::round(t)) < 1e-9) ints.push_back(t);
    if (ints.size() >= 2) xt = ints;
  }
  if (!spec.x_ticks.empty()) {
    xt.clear();
    for (double t : spec.x_ticks)
      if (t >= xr.lo && t <= xr.hi) xt.push_back(t);
  }
  const auto yt = nice_ticks(yr.lo, yr.hi, std::max(2, area.height / 80));
  // Label decimals follow the tick step; explicit ticks get none when all are integers, else two.
  double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1;
  if (!spec.x_ticks.empty()) {
    xstep = 1;
    for (double t : xt)
      if (std::abs(t - std::round(t)) > 1e-9) xstep = 0.01;
  }
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  for (double t : xt) {
    const int px = to_px(t, yr.lo).x;
    cv::line(img, {px, area.y}, {px, area.y + area.height}, kGrid, 1);
    cv::line(img, {px, area.y + area.height}, {px, area.y + area.height + 6}, kInk, 1);
    const std::string l = tick_label(t, xstep);
    text(img, l, {px - text_size(l, kTickFont).width / 2, area.y + area.height + 24}, kTickFont, kInk);
  }
  for (double t : yt) {
    const int py = to_px(xr.lo, t).y;
    cv::line(img, {area.x, py}, {area.x + area.width, py}, kGrid, 1);
    cv::line(img, {area.x - 6, py}, {area.x, py}, kInk, 1);
    const std::string l = tick_label(t, ystep);
    const cv::Size sz = text_size(l, kTickFont);
    text(img, l, {area.x - 10 - sz.width, py + sz.height / 2}, kTickFont, kInk);
  }
  cv::rectangle(img, area, kInk, 1);

  // Data, clipped to the plot area.
  cv::Mat plot = img(area);
  const cv::Point origin(area.x, area.y);
  for (const auto& s : series) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const cv::Point p = to_px(s.x[i], s.y[i]) - origin;
      pts.push_back(p);
      if (i < s.y_err.size() && std::isfinite(s.y_err[i]) && s.y_err[i] > 0) {
        const cv::Point lo = to_px(s.x[i], s.y[i] - s.y_err[i]) - origin, hi = to_px(s.x[i], s.y[i] + s.y_err[i]) - origin;
        cv::line(plot, lo, hi, s.colour, 1, cv::LINE_AA);
        cv::line(plot, lo - cv::Point(5, 0), lo + cv::Point(5, 0), s.colour, 1, cv::LINE_AA);
        cv::line(plot, hi - cv::Point(5, 0), hi + cv::Point(5, 0), s.colour, 1, cv::LINE_AA);
      }
    }
    using St = PlotSeries::Style;
    if (s.style == St::segments) {
      for (size_t i = 0; i + 1 < pts.size(); i += 2) cv::line(plot, pts[i], pts[i + 1], s.colour, s.thickness, cv::LINE_AA);
      continue;
    }
    if ((s.style == St::line || s.style == St::line_markers) && pts.size() > 1)
      cv::polylines(plot, pts, false, s.colour, s.thickness, cv::LINE_AA);
    if (s.style == St::markers || s.style == St::line_markers)
      for (const auto& p : pts) marker(plot, p, s.colour);
  }

  // Legend in the quadrant with the fewest data points.
  std::vector<const PlotSeries*> listed;
  for (const auto& s : series)
    if (!s.label.empty()) listed.push_back(&s);
  const auto legend_sample = [&](const PlotSeries& s, int x, int y) {  // line and/or marker, then the label
    if (s.style != PlotSeries::Style::markers)
      cv::line(img, {x, y}, {x + 30, y}, s.colour, std::max(2, s.thickness), cv::LINE_AA);
    if (s.style == PlotSeries::Style::markers || s.style == PlotSeries::Style::line_markers)
      marker(img, {x + 15, y}, s.colour);
    text(img, s.label, {x + 38, y + 5}, kTickFont, kInk);
  };
  if (!listed.empty() && spec.legend_above) {
    int total = 0;
    for (const auto* s : listed) total += 38 + text_size(s->label, kTickFont).width + 24;
    int x = std::max(5, (spec.width - total) / 2);
    for (const auto* s : listed) {
      legend_sample(*s, x, kTop + 8);
      x += 38 + text_size(s->label, kTickFont).width + 24;
    }
  } else if (!listed.empty()) {
    int w = 0;
    for (const auto* s : listed) w = std::max(w, text_size(s->label, kTickFont).width);
    const int row = 24, box_w = w + 56, box_h = int(listed.size()) * row + 10;
    // The corner whose box would hide the least drawn data.
    int q = 0;
    size_t least = std::numeric_limits<size_t>::max();
    for (int c = 0; c < 4; ++c) {
      const int x = (c & 1) ? area.x + area.width - box_w - 10 : area.x + 10;
      const int y = (c & 2) ? area.y + area.height - box_h - 10 : area.y + 10;
      cv::Mat inked;
      cv::inRange(img(cv::Rect(x, y, box_w, box_h) & cv::Rect(0, 0, img.cols, img.rows)), kGrid, kWhite, inked);
      const size_t hidden = size_t(inked.total()) - size_t(cv::countNonZero(inked));
      if (hidden < least) {
        least = hidden;
        q = c;
      }
    }
    const int bx = (q & 1) ? area.x + area.width - box_w - 10 : area.x + 10;
    const int by = (q & 2) ? area.y + area.height - box_h - 10 : area.y + 10;
    cv::rectangle(img, {bx, by, box_w, box_h}, kWhite, cv::FILLED);
    cv::rectangle(img, {bx, by, box_w, box_h}, cv::Scalar(160, 160, 160), 1);
    for (size_t i = 0; i < listed.size(); ++i) {
      const auto& s = *listed[i];
      legend_sample(s, bx + 8, by + 5 + int(i) * row + row / 2);
    }
  }

  // Title and axis labels.
  double title_scale = kTitleFont;  // shrink a long title until it fits
  while (title_scale > 0.45 && text_size(spec.title, title_scale, 2).width > spec.width - 20) title_scale -= 0.05;
  const cv::Size ts = text_size(spec.title, title_scale, 2);
  text(img, spec.title, {std::max(5, (spec.width - ts.width) / 2), 35}, title_scale, kInk, 2);
  const cv::Size xs = text_size(spec.x_label, kLabelFont);
  text(img, spec.x_label, {area.x + (area.width - xs.width) / 2, spec.height - 20}, kLabelFont, kInk);
  vertical_text(img, spec.y_label, {22, area.y + area.height / 2}, kLabelFont);
  return img;
}

void save_png(const std::filesystem::path& file, const cv::Mat& image, bool overwrite) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw io::IoError(file.string() + ": PNG encoding failed");
  io::AtomicFile out(file, overwrite);
  out.write(png.data(), png.size());
  out.commit();
}

}  // namespace vge::eval

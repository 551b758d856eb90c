#pragma once
// Colour previews of per-pixel values (depth, confidence): what a person opens to look at
// a map that a 16-bit PNG or a PFM shows as black. The values are mapped linearly between
// lo and hi through an OpenCV colour map (turbo for depth, viridis for confidence; values
// outside are clamped), pixels without a value are black, and a legend strip below the
// image names the quantity and its units and shows the colour bar from lo to hi.
#include <string>

#include <opencv2/core.hpp>

namespace vge::io {

struct ValueRange {
  double lo = 0, hi = 1;
};

// The [lo_percent, hi_percent] percentiles of the finite values of a CV_32FC1 map (robust
// to a few wild pixels); {0, 1} when there are none, widened when lo == hi.
ValueRange robust_range(const cv::Mat& values, double lo_percent = 2, double hi_percent = 98);

// Height in pixels of the legend strip render_preview adds below an image `width` wide.
int preview_legend_height(int width);

// values: CV_32FC1. Returns CV_8UC3 (BGR), values.cols wide and values.rows +
// preview_legend_height(values.cols) high. colormap: cv::COLORMAP_*. title: ASCII.
cv::Mat render_preview(const cv::Mat& values, ValueRange range, int colormap, const std::string& title);

// The colour map's colour for a value in [0, 1] (what the bar shows at that fraction).
cv::Vec3b colormap_colour(int colormap, double fraction);

}  // namespace vge::io

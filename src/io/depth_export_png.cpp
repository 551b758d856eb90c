#include <cmath>
#include <cstdint>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/depth_export.h"
#include "io/png_text.h"

namespace vge::io {

DepthPngReport write_depth_png16(const std::filesystem::path& file, const cv::Mat& depth, const std::string& units,
                                 bool overwrite) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw Error(file.string() + ": depth map must be a non-empty single-channel float32 image");
  DepthPngReport report;
  cv::Mat scaled(depth.size(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x);
      const double v = std::round(double(d) * kDepthPngUnitsPerMetre);
      uint16_t out = 0;
      if (!std::isfinite(d) || d <= 0) ++report.invalid;
      else if (v > 65535.0 || v < 1.0) ++report.out_of_range;  // 0 would read as "no depth"
      else { out = uint16_t(v); ++report.valid; }
      scaled.at<uint16_t>(y, x) = out;
    }
  write_png_with_text(file, scaled,
                      {{kDepthScaleKeyword, std::to_string(int(kDepthPngUnitsPerMetre))}, {kDepthUnitsKeyword, units}},
                      overwrite);
  return report;
}

DepthPngReport write_depth_png_mm(const std::filesystem::path& file, const cv::Mat& depth_m, bool overwrite) {
  return write_depth_png16(file, depth_m, "metres", overwrite);
}

cv::Mat read_depth_png(const std::filesystem::path& file, double fallback_units_per_metre, double* units_per_metre) {
  const auto text = read_png_text(file);
  double scale = fallback_units_per_metre;
  if (const auto it = text.find(kDepthScaleKeyword); it != text.end()) {
    try {
      scale = std::stod(it->second);
    } catch (const std::exception&) {
      throw IoError(file.string() + ": unreadable depth_scale '" + it->second + "'");
    }
    if (!(scale > 0)) throw IoError(file.string() + ": depth_scale must be positive");
  }
  const cv::Mat raw = cv::imread(file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.empty() || raw.type() != CV_16UC1) throw IoError(file.string() + ": not a 16-bit single-channel PNG");
  cv::Mat metres;
  raw.convertTo(metres, CV_32F, 1.0 / scale);
  if (units_per_metre) *units_per_metre = scale;
  return metres;
}

}  // namespace vge::io

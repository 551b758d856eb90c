#include "pipeline/depth_exports.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"
#include "io/color_preview.h"
#include "io/depth_export.h"
#include "io/png_text.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Frame s of a [S, H, W] map, NaN outside the image content.
cv::Mat frame_map(const std::vector<float>& maps, int64_t s, int64_t H, int64_t W, const PixelRect& rect) {
  cv::Mat m(int(H), int(W), CV_32FC1, cv::Scalar(kNaN));
  const float* d = maps.data() + s * H * W;
  for (int64_t y = rect.y0; y < rect.y1; ++y)
    for (int64_t x = rect.x0; x < rect.x1; ++x) m.at<float>(int(y), int(x)) = d[y * W + x];
  return m;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// One preview PNG: the map at the original resolution, colour-mapped, with its legend and
// the same facts as PNG text (quantity, units, range, resolution).
nlohmann::json write_preview(const fs::path& folder, const std::string& rel, const cv::Mat& model_map,
                             const io::ImageTransform& t, int colormap, const char* colormap_name,
                             const std::string& quantity, const std::string& units, const std::string& title) {
  const double scale = std::min(1.0, double(kPreviewMaxSide) / std::max(t.original_width, t.original_height));
  const cv::Mat original = to_original_pixels(model_map, t, scale);
  const io::ValueRange range = io::robust_range(original);
  const cv::Mat image = io::render_preview(original, range, colormap, title);
  io::write_png_with_text(folder / rel, image,
                          {{"quantity", quantity},
                           {"units", units},
                           {"range_min", number(range.lo)},
                           {"range_max", number(range.hi)},
                           {"colormap", colormap_name},
                           {"resolution", std::to_string(original.cols) + "x" + std::to_string(original.rows) +
                                              " (legend strip below)"},
                           {"pixels_per_original_pixel", number(scale)}},
                          false);
  return {{"file", rel},
          {"colormap", colormap_name},
          {"range", {range.lo, range.hi}},
          {"range_percentiles", {2, 98}},
          {"pixels_per_original_pixel", scale},
          {"width", image.cols},
          {"height", image.rows},
          {"legend_height", io::preview_legend_height(image.cols)}};
}

}  // namespace

cv::Mat to_original_pixels(const cv::Mat& model_map, const io::ImageTransform& t, double scale) {
  const int W = std::max(1, int(std::lround(t.original_width * scale)));
  const int H = std::max(1, int(std::lround(t.original_height * scale)));
  const PixelRect rect = content_rect(t, model_map.rows, model_map.cols);
  // The nearest model pixel; at the image's last column and row that rounds one past the
  // content (pixel u sits at u / scale: no model pixel lies beyond the last), so it is
  // clamped back; further out (what crop cut off) there is no value.
  auto nearest = [](double v, int64_t lo, int64_t hi) {
    const int64_t i = std::lround(v);
    return i < lo || i > hi ? -1.0f : float(std::min(i, hi - 1));
  };
  cv::Mat map_x(H, W, CV_32FC1), map_y(H, W, CV_32FC1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const io::PixelXY m = t.to_model(x / scale, y / scale);
      map_x.at<float>(y, x) = nearest(m.x, rect.x0, rect.x1);
      map_y.at<float>(y, x) = nearest(m.y, rect.y0, rect.y1);
    }
  cv::Mat out;
  cv::remap(model_map, out, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(kNaN));
  return out;
}

DepthExportSummary write_depth_exports(const fs::path& folder, const model::VggtOutputs& out,
                                       const std::vector<FrameGeometry>& frames, std::optional<double> metres_per_unit) {
  DepthExportSummary sum;
  sum.frames = nlohmann::json::array();
  const size_t HW = size_t(out.H * out.W);
  if (out.depth.size() != size_t(out.S) * HW || out.depth_conf.size() != size_t(out.S) * HW) return sum;
  std::error_code ec;
  fs::create_directories(folder / "depth", ec);
  if (ec) throw io::IoError((folder / "depth").string() + ": cannot create folder: " + ec.message());
  auto add = [&](const std::string& rel) {
    sum.files.push_back(rel);
    return rel;
  };
  for (size_t s = 0; s < frames.size(); ++s) {
    const auto& f = frames[s];
    const auto& t = f.transform;
    const PixelRect rect = content_rect(t, out.H, out.W);
    const std::string stem = "depth/" + fs::path(f.export_name).stem().string();
    const cv::Mat depth = frame_map(out.depth, int64_t(s), out.H, out.W, rect);
    const cv::Mat conf = frame_map(out.depth_conf, int64_t(s), out.H, out.W, rect);

    nlohmann::json j{{"frame", f.export_name},
                     {"units", metres_per_unit ? "metres (Sim(3)-aligned to ground truth)" : "up to scale"},
                     {"model_resolution", {{"width", out.W}, {"height", out.H}}},
                     {"original_resolution", {{"width", t.original_width}, {"height", t.original_height}}},
                     {"to_model_pixels", {{"scale_x", t.scale_x}, {"scale_y", t.scale_y},
                                          {"offset_x", t.offset_x}, {"offset_y", t.offset_y},
                                          {"rule", "x_model = x_original * scale_x + offset_x (y likewise)"}}}};
    const auto up = io::write_depth_png16(folder / add(stem + "_depth_up_to_scale.png"), depth, "up to scale", false);
    io::write_depth_pfm(folder / add(stem + "_depth_up_to_scale.pfm"), depth, false);
    io::write_depth_pfm(folder / add(stem + "_confidence.pfm"), conf, false);
    j["up_to_scale"] = {{"pfm", stem + "_depth_up_to_scale.pfm"},
                        {"png", stem + "_depth_up_to_scale.png"},
                        {"png_values_per_unit", io::kDepthPngUnitsPerMetre},
                        {"png_valid_pixels", up.valid},
                        {"png_out_of_range_pixels", up.out_of_range}};
    j["confidence"] = {{"pfm", stem + "_confidence.pfm"}, {"meaning", "1 + exp(x): >= 1, higher is more certain"}};

    cv::Mat shown = depth;
    std::string units = "up to scale", title = "depth (up to scale)";
    if (metres_per_unit) {
      const cv::Mat metric = depth * *metres_per_unit;
      const auto mm = io::write_depth_png_mm(folder / add(stem + "_depth_metric_mm.png"), metric, false);
      io::write_depth_pfm(folder / add(stem + "_depth_metric.pfm"), metric, false);
      j["metric"] = {{"pfm", stem + "_depth_metric.pfm"},
                     {"png", stem + "_depth_metric_mm.png"},
                     {"metres_per_unit", *metres_per_unit},
                     {"from", "eval.json alignment.scale (Sim(3) of the camera centres to ground truth)"},
                     {"png_valid_pixels", mm.valid},
                     {"png_out_of_range_pixels", mm.out_of_range}};
      shown = metric;
      units = "metres";
      title = "depth (m, Sim(3) to ground truth)";
    }
    j["previews"] = {
        {"depth", write_preview(folder, add(stem + "_depth_preview.png"), shown, t, cv::COLORMAP_TURBO, "turbo",
                                "depth", units, title)},
        {"confidence", write_preview(folder, add(stem + "_confidence_preview.png"), conf, t, cv::COLORMAP_VIRIDIS,
                                     "viridis", "depth confidence", "1 + exp(x), >= 1", "depth confidence (>= 1, higher is surer)")}};
    io::write_file_atomic(folder / add(stem + ".json"), j.dump(2) + "\n", false);
    j["sidecar"] = stem + ".json";
    sum.frames.push_back(j);
  }
  return sum;
}

}  // namespace vge::pipeline

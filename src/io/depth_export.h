#pragma once
// Depth map exports:
//  * 16-bit PNG: value = round(depth * 1000), 0 = no depth (non-finite, <= 0, under
//    0.0005 or beyond 65.535 depth units). The scale is recorded inside the file in a PNG
//    tEXt chunk "depth_scale" = "1000" (values per depth unit), and the unit in
//    "depth_units" ("metres", or "up to scale" for VGGT's own depth, whose unit is the
//    scene's arbitrary one), so a reader never has to guess them (TUM's own depth PNGs
//    use 5000 per metre and say so only in their documentation).
//  * float32 PFM ("Pf", little-endian, bottom row first as the format says): the
//    exact values, non-finite ones included.
// Depth maps are single-channel CV_32F cv::Mat (metres, or scene units).
#include <cstddef>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace vge::io {

constexpr double kDepthPngUnitsPerMetre = 1000.0;
constexpr const char* kDepthScaleKeyword = "depth_scale";
constexpr const char* kDepthUnitsKeyword = "depth_units";

struct DepthPngReport {
  size_t valid = 0;         // pixels written with a depth
  size_t invalid = 0;       // non-finite or <= 0: written as 0
  size_t out_of_range = 0;  // under 0.5 mm or beyond 65.535 m: written as 0
};

// Atomic write; throws vge::Error when depth is not a non-empty CV_32FC1 matrix. `units`
// goes into the depth_units chunk.
DepthPngReport write_depth_png16(const std::filesystem::path& file, const cv::Mat& depth, const std::string& units,
                                 bool overwrite = false);
// Depth in metres: millimetres in the file.
DepthPngReport write_depth_png_mm(const std::filesystem::path& file, const cv::Mat& depth_m, bool overwrite = false);

// Reads a 16-bit depth PNG into metres (0 stays 0). The scale comes from the
// file's depth_scale chunk, else `fallback_units_per_metre` (TUM: 5000).
// `units_per_metre` (optional) receives the scale used.
cv::Mat read_depth_png(const std::filesystem::path& file, double fallback_units_per_metre = kDepthPngUnitsPerMetre,
                       double* units_per_metre = nullptr);

void write_depth_pfm(const std::filesystem::path& file, const cv::Mat& depth, bool overwrite = false);
cv::Mat read_depth_pfm(const std::filesystem::path& file);

}  // namespace vge::io

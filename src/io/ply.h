#pragma once
// Point clouds and the PLY files they travel in: binary little-endian, one vertex
// element with float x y z, uchar red green blue and float confidence (the
// per-point confidence VGGT predicts), readable by MeshLab, CloudCompare, Open3D.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace vge::io {

struct PointCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::array<uint8_t, 3>> rgb;  // empty, or one per point
  std::vector<float> confidence;            // empty, or one per point
  size_t size() const { return xyz.size(); }
};

// Which points an export keeps.
struct ConfidenceFilter {
  enum class Mode { keep_all, threshold, percentile };
  Mode mode = Mode::keep_all;
  double value = 0;  // threshold: keep confidence >= value; percentile: keep the top (100 - value) %
  static ConfidenceFilter threshold(double t) { return {Mode::threshold, t}; }
  static ConfidenceFilter percentile(double p) { return {Mode::percentile, p}; }
};

// Percentile as numpy's default (linear between order statistics), p in [0, 100].
double confidence_percentile(const std::vector<float>& confidence, double p);
// Keeps points with confidence >= the threshold (or >= the percentile's value,
// as VGGT's demo filters). Needs confidences unless mode is keep_all; throws vge::Error.
PointCloud filter_by_confidence(const PointCloud& cloud, const ConfidenceFilter& filter);

// Atomic write. rgb/confidence properties appear only when the cloud has them.
// Throws vge::Error when their lengths differ from xyz.
void write_ply(const std::filesystem::path& file, const PointCloud& cloud, bool overwrite = false);

// Reads binary little-endian PLY whose first element is "vertex" with x, y, z
// and optionally red/green/blue and confidence (any scalar types; other
// properties and later elements are skipped). IoError naming the file otherwise.
// Colours outside 0..255 (a float or 16-bit colour property) are refused, not wrapped.
PointCloud read_ply(const std::filesystem::path& file);
// The same on a file's bytes already in memory; `label` names them in messages.
PointCloud parse_ply(std::string_view bytes, const std::string& label);

}  // namespace vge::io

#pragma once
// The points a page carries, chosen and packed so that millions of them stay a page a
// browser opens: at most `max_points`, a deterministic random subset (the same on every run
// and platform), ordered by ascending confidence so that the page's confidence slider is a
// draw range (no per-frame filtering), positions quantised to int16 in the cloud's box.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/ply.h"

namespace vge::view {

// Exactly min(n, k) indices in ascending order, each subset equally likely (Knuth's selection
// sampling, Algorithm S) from a fixed splitmix64 stream: deterministic and portable.
std::vector<size_t> sample_indices(size_t n, size_t k, uint64_t seed = 0);

struct PagePoints {
  size_t in_file = 0;         // points in points.ply
  size_t non_finite = 0;      // of those, dropped for a non-finite coordinate or a NaN confidence
  // Positions: x = centre + q / 32767 * half_extent per axis (the page's GPU does this).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), half_extent = Eigen::Vector3d::Ones();
  std::vector<int16_t> xyz;   // 3 per point
  std::vector<uint8_t> rgb;   // 3 per point; empty when the file has no colour
  // Confidence of the point at rank floor(k * n / 1000), k = 0..1000 (clamped to the last):
  // what the page's slider shows; empty when the file has no confidence.
  std::vector<float> confidence_at_permille;
  size_t size() const { return xyz.size() / 3; }
};

PagePoints pack_points(const io::PointCloud& cloud, size_t max_points);

}  // namespace vge::view

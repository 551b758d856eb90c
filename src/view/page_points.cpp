#include "view/page_points.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vge::view {

namespace {

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from the top 53 bits.
double unit(uint64_t& state) { return double(splitmix64(state) >> 11) * 0x1.0p-53; }

int16_t quantise(double x, double centre, double half) {
  return int16_t(std::lround(std::clamp((x - centre) / half, -1.0, 1.0) * 32767.0));
}

}  // namespace

std::vector<size_t> sample_indices(size_t n, size_t k, uint64_t seed) {
  std::vector<size_t> out;
  if (k >= n) {
    out.resize(n);
    std::iota(out.begin(), out.end(), size_t(0));
    return out;
  }
  out.reserve(k);
  uint64_t state = seed;
  for (size_t i = 0; i < n && out.size() < k; ++i)
    if (double(n - i) * unit(state) < double(k - out.size())) out.push_back(i);
  return out;
}

PagePoints pack_points(const io::PointCloud& cloud, size_t max_points) {
  PagePoints p;
  p.in_file = cloud.size();
  const bool has_conf = cloud.confidence.size() == cloud.size(), has_rgb = cloud.rgb.size() == cloud.size();
  // A NaN confidence would break the sort's ordering: such a point is dropped like a NaN position.
  std::vector<size_t> finite;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.xyz[i].allFinite() && !(has_conf && std::isnan(cloud.confidence[i]))) finite.push_back(i);
  p.non_finite = cloud.size() - finite.size();
  std::vector<size_t> chosen;
  for (size_t j : sample_indices(finite.size(), max_points)) chosen.push_back(finite[j]);

  if (has_conf)  // stable: points of equal confidence keep the file's order
    std::stable_sort(chosen.begin(), chosen.end(),
                     [&](size_t a, size_t b) { return cloud.confidence[a] < cloud.confidence[b]; });
  if (!chosen.empty()) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (size_t i : chosen) {
      lo = lo.cwiseMin(cloud.xyz[i].cast<double>());
      hi = hi.cwiseMax(cloud.xyz[i].cast<double>());
    }
    p.centre = (lo + hi) / 2;
    // A flat axis still needs a non-zero scale (the page multiplies by it).
    p.half_extent = ((hi - lo) / 2).cwiseMax(1e-9);
  }
  p.xyz.reserve(chosen.size() * 3);
  for (size_t i : chosen)
    for (int a = 0; a < 3; ++a) p.xyz.push_back(quantise(cloud.xyz[i][a], p.centre[a], p.half_extent[a]));
  if (has_rgb) {
    p.rgb.reserve(chosen.size() * 3);
    for (size_t i : chosen) p.rgb.insert(p.rgb.end(), cloud.rgb[i].begin(), cloud.rgb[i].end());
  }
  if (has_conf && !chosen.empty()) {
    for (size_t k = 0; k <= 1000; ++k)
      p.confidence_at_permille.push_back(cloud.confidence[chosen[std::min(chosen.size() - 1, k * chosen.size() / 1000)]]);
  }
  return p;
}

}  // namespace vge::view

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "io/atomic_file.h"
#include "io/ply.h"

namespace vge::io {

static_assert(std::endian::native == std::endian::little, "PLY writer copies host floats as little-endian bytes");

double confidence_percentile(const std::vector<float>& confidence, double p) {
  if (confidence.empty()) throw Error("confidence percentile of an empty cloud");
  if (!(p >= 0 && p <= 100)) throw Error("confidence percentile must be in [0, 100], got " + std::to_string(p));
  std::vector<float> v(confidence);
  std::sort(v.begin(), v.end());
  const double pos = p / 100.0 * double(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  return double(v[lo]) + (pos - double(lo)) * (double(v[hi]) - double(v[lo]));
}

PointCloud filter_by_confidence(const PointCloud& cloud, const ConfidenceFilter& filter) {
  if (filter.mode == ConfidenceFilter::Mode::keep_all) return cloud;
  if (cloud.confidence.size() != cloud.size())
    throw Error("confidence filter: the point cloud has no per-point confidence");
  if (cloud.size() == 0) return cloud;
  const double t = filter.mode == ConfidenceFilter::Mode::threshold ? filter.value
                                                                     : confidence_percentile(cloud.confidence, filter.value);
  PointCloud out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!(double(cloud.confidence[i]) >= t)) continue;
    out.xyz.push_back(cloud.xyz[i]);
    if (!cloud.rgb.empty()) out.rgb.push_back(cloud.rgb[i]);
    out.confidence.push_back(cloud.confidence[i]);
  }
  return out;
}

void write_ply(const std::filesystem::path& file, const PointCloud& cloud, bool overwrite) {
  const bool has_rgb = !cloud.rgb.empty(), has_conf = !cloud.confidence.empty();
  if ((has_rgb && cloud.rgb.size() != cloud.size()) || (has_conf && cloud.confidence.size() != cloud.size()))
    throw Error(file.string() + ": point cloud has " + std::to_string(cloud.size()) + " points but " +
                std::to_string(cloud.rgb.size()) + " colours and " + std::to_string(cloud.confidence.size()) +
                " confidences");
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by vggt-edge\n";
  header += "element vertex " + std::to_string(cloud.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (has_rgb) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (has_conf) header += "property float confidence\n";
  header += "end_header\n";

  const size_t record = 12 + (has_rgb ? 3 : 0) + (has_conf ? 4 : 0);
  std::string body(record * cloud.size(), '\0');
  char* p = body.data();
  for (size_t i = 0; i < cloud.size(); ++i) {
    std::memcpy(p, cloud.xyz[i].data(), 12);
    p += 12;
    if (has_rgb) {
      std::memcpy(p, cloud.rgb[i].data(), 3);
      p += 3;
    }
    if (has_conf) {
      std::memcpy(p, &cloud.confidence[i], 4);
      p += 4;
    }
  }
  AtomicFile out(file, overwrite);
  out.write(header);
  out.write(body);
  out.commit();
}

}  // namespace vge::io

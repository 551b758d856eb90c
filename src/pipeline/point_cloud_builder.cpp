// The per-frame world point maps, and build_point_cloud: one point per image pixel of every
// frame, then the confidence filter.
#include <algorithm>
#include <cmath>

#include "pipeline/scene_exports.h"
#include "vggt_edge/error.h"

namespace vge::pipeline {

PointSource parse_point_source(const std::string& s) {
  if (s == "depth") return PointSource::DepthUnprojection;
  if (s == "points") return PointSource::PointHead;
  throw UsageError("--points-from " + s + ": expected depth (depth map + camera) or points (the point head)");
}

const char* point_source_name(PointSource s) {
  return s == PointSource::DepthUnprojection ? "depth" : "points";
}

bool PointMaps::usable(int64_t s, int64_t y, int64_t x, double min_confidence) const {
  const float* p = point(s, y, x);
  const float c = confidence(s, y, x);
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(c) && c >= min_confidence;
}

PointMaps world_point_maps(const model::VggtOutputs& out, const std::vector<FrameGeometry>& frames, PointSource source) {
  const int64_t S = out.S, HW = out.H * out.W;
  const bool from_depth = source == PointSource::DepthUnprojection;
  PointMaps m{S, out.H, out.W, {}, from_depth ? out.depth_conf : out.world_points_conf};
  if (from_depth && (out.depth.size() != size_t(S * HW) || m.conf.size() != size_t(S * HW)))
    throw Error("points from depth need the depth and camera heads (--heads camera,depth,...)");
  if (!from_depth && (out.world_points.size() != size_t(S * HW * 3) || m.conf.size() != size_t(S * HW)))
    throw Error("points from the point head need --heads ...,point");
  if (!from_depth) {
    m.xyz = out.world_points;
    return m;
  }
  m.xyz.resize(size_t(S * HW * 3));
  for (int64_t s = 0; s < S; ++s) {
    const auto world = model::unproject_depth(out.depth.data() + s * HW, out.H, out.W, frames[size_t(s)].model_camera);
    std::transform(world.begin(), world.end(), m.xyz.begin() + s * HW * 3, [](double v) { return float(v); });
  }
  return m;
}

std::array<uint8_t, 3> pixel_rgb(const io::ImageBatch& batch, int64_t s, int64_t y, int64_t x) {
  const int64_t HW = int64_t(batch.H) * batch.W, p = y * batch.W + x;
  const float* img = batch.images.data() + size_t(s) * 3 * HW;
  std::array<uint8_t, 3> rgb;
  for (int k = 0; k < 3; ++k)
    rgb[size_t(k)] = uint8_t(std::lround(std::clamp(img[size_t(k) * HW + p], 0.0f, 1.0f) * 255.0f));
  return rgb;
}

io::PointCloud build_point_cloud(const PointMaps& maps, const io::ImageBatch& batch,
                                 const std::vector<FrameGeometry>& frames, const CloudOptions& o, CloudStats* stats) {
  if (batch.H != maps.H || batch.W != maps.W || batch.S != maps.S) throw Error("internal: model output and input sizes differ");
  io::PointCloud cloud;
  for (int64_t s = 0; s < maps.S; ++s) {
    const PixelRect rect = content_rect(frames[size_t(s)].transform, maps.H, maps.W);
    for (int64_t y = rect.y0; y < rect.y1; ++y)
      for (int64_t x = rect.x0; x < rect.x1; ++x) {
        if (!maps.usable(s, y, x, -INFINITY)) continue;
        const float* p = maps.point(s, y, x);
        cloud.xyz.emplace_back(p[0], p[1], p[2]);
        cloud.rgb.push_back(pixel_rgb(batch, s, y, x));
        cloud.confidence.push_back(maps.confidence(s, y, x));
      }
  }
  CloudStats st;
  st.candidates = cloud.size();
  if (cloud.size() == 0) throw Error("the model produced no finite point (all depths or confidences are NaN/Inf)");
  const auto filter = o.threshold >= 0 ? io::ConfidenceFilter::threshold(o.threshold)
                                       : io::ConfidenceFilter::percentile(o.percentile);
  st.threshold = o.threshold >= 0 ? o.threshold : io::confidence_percentile(cloud.confidence, o.percentile);
  io::PointCloud kept = io::filter_by_confidence(cloud, filter);
  st.kept = kept.size();
  if (stats) *stats = st;
  return kept;
}

}  // namespace vge::pipeline

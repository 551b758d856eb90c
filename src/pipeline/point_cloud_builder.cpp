// build_point_cloud: one point per image pixel of every frame, then the confidence filter.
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

io::PointCloud build_point_cloud(const model::VggtOutputs& out, const io::ImageBatch& batch,
                                 const std::vector<FrameGeometry>& frames, const CloudOptions& o, CloudStats* stats) {
  const int64_t S = out.S, H = out.H, W = out.W, HW = H * W;
  const bool from_depth = o.source == PointSource::DepthUnprojection;
  const auto& conf = from_depth ? out.depth_conf : out.world_points_conf;
  if (from_depth && (out.depth.size() != size_t(S * HW) || conf.size() != size_t(S * HW)))
    throw Error("points from depth need the depth and camera heads (--heads camera,depth,...)");
  if (!from_depth && (out.world_points.size() != size_t(S * HW * 3) || conf.size() != size_t(S * HW)))
    throw Error("points from the point head need --heads ...,point");
  if (batch.H != H || batch.W != W || batch.S != S) throw Error("internal: model output and input sizes differ");

  io::PointCloud cloud;
  for (int64_t s = 0; s < S; ++s) {
    std::vector<double> unprojected;
    if (from_depth) unprojected = model::unproject_depth(out.depth.data() + s * HW, H, W, frames[size_t(s)].model_camera);
    const PixelRect rect = content_rect(frames[size_t(s)].transform, H, W);
    const float* img = batch.images.data() + size_t(s) * 3 * HW;
    for (int64_t y = rect.y0; y < rect.y1; ++y)
      for (int64_t x = rect.x0; x < rect.x1; ++x) {
        const int64_t p = y * W + x;
        Eigen::Vector3f xyz;
        for (int k = 0; k < 3; ++k)
          xyz[k] = from_depth ? float(unprojected[size_t(p * 3 + k)]) : out.world_points[size_t((s * HW + p) * 3 + k)];
        const float c = conf[size_t(s * HW + p)];
        if (!xyz.allFinite() || !std::isfinite(c)) continue;
        std::array<uint8_t, 3> rgb;
        for (int k = 0; k < 3; ++k)
          rgb[size_t(k)] = uint8_t(std::lround(std::clamp(img[size_t(k) * HW + p], 0.0f, 1.0f) * 255.0f));
        cloud.xyz.push_back(xyz);
        cloud.rgb.push_back(rgb);
        cloud.confidence.push_back(c);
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

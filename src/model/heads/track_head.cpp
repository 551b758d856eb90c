#include "model/heads/track_head.h"

#include <cmath>

#include "model/heads/dpt_head.h"
#include "runtime/vk_check.h"

namespace vge::model {

void check_query_points(const Shape& shape, const std::vector<float>& xy) {
  if (shape.size() != 2 || shape[1] != 2 || shape[0] < 1 || size_t(numel(shape)) != xy.size())
    throw Error("query_points must be [N, 2] (x, y pixel coordinates in frame 0, N >= 1), got " + shape_string(shape) +
                " with " + std::to_string(xy.size()) + " values");
  for (size_t i = 0; i < xy.size(); ++i)
    if (!std::isfinite(xy[i]))
      throw Error("query_points: point " + std::to_string(i / 2) + " is not finite (" + std::to_string(xy[i]) + ")");
}

TrackHead::TrackHead(Weights& w, const VggtConfig& cfg) : w_(w), cfg_(cfg) {}

TrackHeadOutputs TrackHead::forward(Recorder& rec, const AggregatorOutput& agg, int64_t S, int64_t H, int64_t W,
                                    const std::vector<float>& query_points, Capture* capture) {
  if (query_points.empty() || query_points.size() % 2 != 0)
    throw Error("query_points must be [N, 2] with N >= 1, got " + std::to_string(query_points.size()) + " values");
  Context& ctx = rec.ctx();
  // feature_maps [S, H/2, W/2, features] NHWC (the reference's [B, S, C, H/2, W/2]).
  DptOutputs features = DptHead(w_, "track_head.feature_extractor", cfg_.track_feature_extractor)
                            .forward(rec, agg, S, H, W, capture);
  Tensor fmaps = Tensor::from_host(ctx, features.preds_shape, features.preds.data(), "track_head.feature_maps");
  features = {};
  track::BaseTrackerPredictor tracker(w_, "track_head.tracker", cfg_.tracker);
  track::TrackerOutputs t = tracker.forward(rec, fmaps, query_points, cfg_.track_head.iters);
  return {std::move(t.coord_preds), std::move(t.vis), std::move(t.conf)};
}

}  // namespace vge::model

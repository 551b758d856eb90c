#pragma once
// vggt/heads/track_head.py TrackHead: a DPT feature extractor (feature_only, down_ratio=2,
// no pos embed) turns the aggregator tokens into per-frame feature maps at half the image
// resolution; BaseTrackerPredictor tracks the query points of frame 0 through them.
#include <vector>

#include "model/aggregator.h"
#include "model/capture.h"
#include "model/config.h"
#include "model/heads/track_modules/base_track_predictor.h"
#include "model/weights.h"

namespace vge::model {

struct TrackHeadOutputs {
  std::vector<std::vector<float>> track_list;  // iterations × [S, N, 2], image pixels (x, y)
  std::vector<float> vis, conf;                // [S, N]
};

class TrackHead {
 public:
  TrackHead(Weights& w, const VggtConfig& cfg);

  // query_points [N, 2]: pixel coordinates (x, y) in frame 0. The feature maps are kept in
  // `capture` (when given) as "track_head.feature_extractor.raw@<first frame>" (NHWC chunks).
  TrackHeadOutputs forward(Recorder& rec, const AggregatorOutput& agg, int64_t S, int64_t H, int64_t W,
                           const std::vector<float>& query_points, Capture* capture = nullptr);

 private:
  Weights& w_;
  VggtConfig cfg_;
};

// Checks query points given as a shape and its flat values: [N, 2], N >= 1, all finite
// (the API's contract on them); throws a vge::Error that names the expected shape.
void check_query_points(const Shape& shape, const std::vector<float>& xy);

}  // namespace vge::model

#pragma once
// vggt/heads/track_modules/base_track_predictor.py BaseTrackerPredictor: iterative point
// tracking on the track feature maps. Per iteration: correlation lookup (CorrBlock) →
// corr_mlp, flow embedding, current track features → EfficientUpdateFormer → coordinate
// and feature updates. Device tensors are track-major (row n*S + s) throughout, so the
// reference's (B N) S permutes are free; coordinates live on the host (N·S·2 values).
#include <string>
#include <vector>

#include "model/config.h"
#include "model/heads/track_modules/blocks.h"
#include "model/layers/block.h"
#include "model/weights.h"

namespace vge::model::track {

struct TrackerOutputs {
  std::vector<std::vector<float>> coord_preds;  // iterations × [S, N, 2], image pixels (x, y)
  std::vector<float> vis, conf;                 // [S, N] after sigmoid (conf empty without predict_conf)
};

class BaseTrackerPredictor {
 public:
  // prefix: "track_head.tracker".
  BaseTrackerPredictor(Weights& w, const std::string& prefix, const TrackerConfig& cfg);

  // fmaps [S, HH, WW, latent_dim] NHWC on the device (normalised in place by fmap_norm);
  // query_points [N, 2] in image pixels of frame 0.
  TrackerOutputs forward(Recorder& rec, const TensorView& fmaps, const std::vector<float>& query_points, int64_t iters);

 private:
  TrackerConfig cfg_;
  LayerNorm fmap_norm_, ffeat_norm_;
  Mlp corr_mlp_;
  Linear ffeat_updater_, vis_predictor_, conf_predictor_;
  std::vector<float> query_ref_token_;  // [2, transformer_dim]
  EfficientUpdateFormer updateformer_;
};

}  // namespace vge::model::track

#pragma once
// vggt/heads/camera_head.py CameraHead: the camera token of the last aggregator
// entry, token_norm, then `num_iterations` refinements: embed_pose(previous
// encoding, or empty_pose_tokens first) → poseLN_modulation (SiLU, Linear → shift,
// scale, gate) → adaLN-modulated tokens + residual → trunk (Blocks attending
// across the S frames) → trunk_norm → pose_branch (Mlp) = delta; encodings
// accumulate the deltas, each iteration's activated encoding is an output.
#include <vector>

#include "model/capture.h"
#include "model/config.h"
#include "model/layers/block.h"
#include "model/weights.h"

namespace vge::model {

class CameraHead {
 public:
  CameraHead(Weights& w, const CameraHeadConfig& cfg);

  // last_entry [S, P, dim_in]: returns pose_enc_list, num_iterations × [S, 9], activated.
  std::vector<std::vector<float>> forward(Recorder& rec, const TensorView& last_entry);

 private:
  CameraHeadConfig cfg_;
  std::vector<Block> trunk_;
  LayerNorm token_norm_, trunk_norm_;
  const Tensor* empty_pose_tokens_ = nullptr;  // [1, 1, 9]
  Linear embed_pose_;                          // 9 → dim_in
  Linear modulation_;                          // poseLN_modulation.1: dim_in → 3 dim_in (after SiLU)
  Mlp pose_branch_;                            // dim_in → dim_in/2 → 9
};

}  // namespace vge::model

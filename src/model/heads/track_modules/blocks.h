#pragma once
// vggt/heads/track_modules/blocks.py: EfficientUpdateFormer (the tracker's update
// transformer: time attention per track, space attention through virtual tracks) and
// CorrBlock (the correlation pyramid and its lookup around the current coordinates).
#include <string>
#include <vector>

#include "model/config.h"
#include "model/heads/track_modules/modules.h"
#include "model/layers/block.h"
#include "model/weights.h"

namespace vge::model::track {

class EfficientUpdateFormer {
 public:
  // prefix: "track_head.tracker.updateformer".
  EfficientUpdateFormer(Weights& w, const std::string& prefix, const TrackerConfig& cfg);

  // input [N*S, input_dim] track-major (row n*S + s) → flow [N*S, output_dim].
  void forward(Recorder& rec, const TensorView& input, int64_t N, int64_t S, const TensorView& flow);

  int64_t input_dim() const { return input_dim_; }
  int64_t output_dim() const { return output_dim_; }

 private:
  Weights& w_;
  std::string prefix_;
  int64_t input_dim_ = 0, hidden_ = 0, output_dim_ = 0, heads_ = 0, virtual_tracks_ = 0;
  LayerNorm input_norm_, output_norm_;
  Linear input_transform_, flow_head_;
  std::vector<float> virtual_tokens_;  // virual_tracks [V, C] (host: repeated over frames per call)
  std::vector<AttnBlock> time_blocks_, space_virtual_blocks_;
  std::vector<CrossAttnBlock> space_point2virtual_blocks_, space_virtual2point_blocks_;
};

// The feature pyramid of CorrBlock(fmaps, num_levels, radius) (multiple_track_feats=False,
// padding_mode="zeros"): level 0 is the (normalised) map, each next level a 2×2 average pool.
class CorrBlock {
 public:
  // fmaps [S, H, W, C] NHWC on the device (kept by reference: it is level 0).
  CorrBlock(Recorder& rec, const TensorView& fmaps, int64_t num_levels, int64_t radius);

  // targets [N*S, C], coords [N*S, 2] track-major, level-0 pixels → out [N*S, levels*(2r+1)²].
  void corr_sample(Recorder& rec, const TensorView& targets, const TensorView& coords, const TensorView& out) const;
  int64_t out_dim() const { return int64_t(levels_.size()) * (2 * radius_ + 1) * (2 * radius_ + 1); }

 private:
  TensorView level0_;
  std::vector<Tensor> pooled_;  // levels 1..L-1
  int64_t radius_ = 0;
  std::vector<TensorView> levels_;
};

}  // namespace vge::model::track

#pragma once
// vggt/models/aggregator.py Aggregator: DINO patch tokens, camera + register tokens
// (frame 0 takes the first of each pair, the other frames the second), then `depth`
// steps of frame attention (tokens of one frame) and global attention (all frames'
// tokens together), with qk-norm and 2D RoPE. Output list entry i =
// cat(frame-block i output, global-block i output) → [S, P, 2C].
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "model/capture.h"
#include "model/config.h"
#include "model/layers/block.h"
#include "model/layers/vision_transformer.h"
#include "model/weights.h"

namespace vge::model {

struct AggregatorOutput {
  std::map<int64_t, Tensor> layers;  // output list entries kept: index → [S, P, 2C], F32 or F16 (see forward)
  int64_t patch_start_idx = 0;
  int64_t tokens_per_frame = 0, grid_h = 0, grid_w = 0;
};

// Called after each aggregator step (progress): step index, steps total.
using Progress = std::function<void(const std::string& stage, int64_t done, int64_t total)>;

class Aggregator {
 public:
  Aggregator(Weights& w, const VggtConfig& cfg);

  // images [S, 3, H, W] in [0, 1] (batch 1). Keeps only the list entries in `keep`
  // (the heads' intermediate layers and the last one), so memory stays lean, stored as
  // `layer_dtype` (F16: rounded once when stored; the heads read them back as fp32).
  AggregatorOutput forward(Recorder& rec, const TensorView& images, const std::set<int64_t>& keep,
                           Capture* capture = nullptr, const Progress& progress = {},
                           DType layer_dtype = DType::F32);

  int64_t depth() const { return cfg_.depth; }

 private:
  Weights& w_;
  AggregatorConfig cfg_;
  DinoVisionTransformer patch_embed_;
  // Blocks are built when they run (their weights streamed in when Weights::streaming()).
  Block block(const char* kind, int64_t i) const;
};

}  // namespace vge::model

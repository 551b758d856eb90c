#pragma once
// vggt/heads/dpt_head.py DPTHead on NHWC feature maps: for each of 4 aggregator
// entries (intermediate_layer_idx), norm → projects (1×1) → uv pos embed →
// resize_layers (ConvT ×4, ConvT ×2, identity, 3×3 stride 2) → scratch.layerN_rn;
// then refinenet4..1 (FeatureFusionBlock: residual conv units, bilinear
// align_corners=True upsampling, out_conv), output_conv1, resize to the image,
// pos embed, output_conv2 and activate_head. Frames run in chunks of
// frames_chunk_size so memory stays bounded.
#include <string>
#include <vector>

#include "model/aggregator.h"
#include "model/capture.h"
#include "model/config.h"
#include "model/weights.h"
#include "ops/conv2d.h"

namespace vge::model {

// nn.Conv2d / nn.ConvTranspose2d with the weight prepared in the GEMM layout.
struct Conv {
  const ops::GemmWeight* weight = nullptr;  // [OC, KH*KW*C] (conv) or [k*k*OC, C] (transpose); fp32 or quantised
  const Tensor* bias = nullptr;
  ops::Conv2dShape shape;
  int64_t in = 0, out = 0;
  bool transpose = false;

  static Conv load(Weights& w, const std::string& prefix, int64_t stride, int64_t pad, bool bias = true);
  static Conv load_transpose(Weights& w, const std::string& prefix);
  // y must have the output shape; returns nothing (NHWC in, NHWC out).
  void forward(Recorder& rec, const TensorView& x, const TensorView& y, ops::Activation act = ops::Activation::None) const;
  Shape output_shape(const Shape& x) const;
};

struct DptOutputs {
  // NHWC [S, H', W', C'] of the last layer: preds (value channels) and conf (feature_only: features).
  std::vector<float> preds, conf;
  Shape preds_shape, conf_shape;
};

class DptHead {
 public:
  DptHead(Weights& w, const std::string& prefix, const DptHeadConfig& cfg);

  // images only give H, W (the head reads tokens). Returns activated preds [S, H, W, out-1]
  // and conf [S, H, W]; feature_only heads return features [S, H/dr, W/dr, features] in preds.
  DptOutputs forward(Recorder& rec, const AggregatorOutput& agg, int64_t S, int64_t H, int64_t W,
                     Capture* capture = nullptr);

  const DptHeadConfig& config() const { return cfg_; }

 private:
  struct ResidualConvUnit {
    Conv conv1, conv2;
  };
  struct FusionBlock {
    bool has_residual = true;
    ResidualConvUnit rcu1, rcu2;
    Conv out_conv;
  };
  Tensor rcu(Recorder& rec, const ResidualConvUnit& u, const TensorView& x) const;
  Tensor fusion(Recorder& rec, const FusionBlock& b, const TensorView& x, const TensorView* skip, int64_t oh,
                int64_t ow) const;
  void add_pos_embed(Recorder& rec, const TensorView& x, int64_t W, int64_t H);
  Tensor chunk_forward(Recorder& rec, const AggregatorOutput& agg, int64_t f0, int64_t n, int64_t H, int64_t W,
                       Capture* capture);

  Weights& w_;
  std::string prefix_;
  DptHeadConfig cfg_;
  const Tensor* norm_w_ = nullptr;
  const Tensor* norm_b_ = nullptr;
  std::vector<Conv> projects_, resize_;  // resize_[2] is the identity (no weights)
  std::vector<Conv> layer_rn_;
  std::vector<FusionBlock> refinenet_;   // refinenet1..4 at indices 0..3
  Conv output_conv1_, output_conv2_0_, output_conv2_2_;
};

}  // namespace vge::model

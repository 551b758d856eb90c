#pragma once
// aggregator.patch_embed: DINOv2 with registers (vggt/layers/vision_transformer.py
// DinoVisionTransformer): 14×14/14 conv patch embed, cls + register tokens, the
// position embedding resized to the patch grid, blocks with LayerScale, final norm.
#include <array>
#include <string>
#include <vector>

#include "model/capture.h"
#include "model/config.h"
#include "model/layers/block.h"
#include "model/weights.h"

namespace vge::model {

// ImageNet mean/std the Aggregator normalises with (not in the checkpoint).
inline constexpr std::array<float, 3> kImagenetMean{0.485f, 0.456f, 0.406f};
inline constexpr std::array<float, 3> kImagenetStd{0.229f, 0.224f, 0.225f};

class DinoVisionTransformer {
 public:
  DinoVisionTransformer(Weights& w, const std::string& prefix, const DinoConfig& cfg);

  // images [F, 3, H, W] in [0, 1]; normalised with ImageNet mean/std first (the
  // Aggregator's step, fused into the patch unfold). Returns x_norm [F, 1+R+P, C]
  // (cls, registers, patches) — VGGT uses the patch rows (x_norm_patchtokens).
  Tensor forward(Recorder& rec, const TensorView& images, Capture* capture = nullptr);

  int64_t embed_dim() const { return cfg_.embed_dim; }
  int64_t special_tokens() const { return 1 + cfg_.num_register_tokens; }

 private:
  const Tensor& pos_embed_for(int64_t gh, int64_t gw);

  Weights& w_;
  std::string prefix_;
  DinoConfig cfg_;
  Linear patch_proj_;  // patch_embed.proj (Conv2d weight viewed as [C, 3*ps*ps])
  LayerNorm norm_;
};

}  // namespace vge::model

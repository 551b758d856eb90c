#pragma once
// DINOv2 image embeddings from VGGT's own aggregator.patch_embed (a DINOv2 ViT-L/14
// with registers) run on the device — selection needs no extra weights.
// Frames: RGB, resized with PIL's bicubic so the short side is `resolution`, centre-
// cropped to resolution × resolution, ImageNet-normalised (inside the patch unfold);
// the embedding is the final-norm CLS token (Pooling::Cls) or the mean of the patch
// tokens (Pooling::MeanPatch), L2-normalised so distances compare directions.
#include <memory>

#include "model/config.h"
#include "model/layers/vision_transformer.h"
#include "model/weights.h"
#include "runtime/context.h"
#include "select/embedder.h"

namespace vge::select {

class DinoEmbedder : public Embedder {
 public:
  // weights: a VGGT checkpoint (tensors aggregator.patch_embed.*); cfg: its configuration.
  DinoEmbedder(const std::filesystem::path& weights, const model::VggtConfig& cfg, Pooling pooling, int resolution);

  std::string name() const override;
  int64_t dim() const override { return cfg_.dino.embed_dim; }
  int64_t batch_size() const override { return 8; }
  void embed(std::span<const cv::Mat> frames, std::span<float> out) override;
  Context* device() override { return &ctx_; }

 private:
  Context ctx_;
  model::VggtConfig cfg_;
  Pooling pooling_;
  int resolution_;
  std::unique_ptr<model::Weights> weights_;
  std::unique_ptr<model::DinoVisionTransformer> dino_;
};

}  // namespace vge::select

#include "select/embedder.h"

#include "select/weightfree_embedder.h"
#include "vggt_edge/error.h"

namespace vge::select {

const char* pooling_name(Pooling p) { return p == Pooling::Cls ? "cls" : "mean"; }

Pooling parse_pooling(const std::string& s) {
  if (s == "cls") return Pooling::Cls;
  if (s == "mean") return Pooling::MeanPatch;
  throw Error("--pooling " + s + ": expected 'cls' (the CLS token) or 'mean' (mean of patch tokens)");
}

std::unique_ptr<Embedder> make_embedder(const EmbedderOptions& options) {
  if (options.weights.empty()) return std::make_unique<WeightFreeEmbedder>();
  if (options.resolution < 14 || options.resolution % 14 != 0)
    throw Error("--embed-res " + std::to_string(options.resolution) +
                ": DINOv2 needs a multiple of its 14-pixel patch (224 or 518)");
  // Seam for the model issue: construct the DINOv2 embedder over VGGT's aggregator.patch_embed
  // here (weights = the VGGT checkpoint, tensors aggregator.patch_embed.*, or a torch-hub DINOv2
  // checkpoint), batched on the GPU with batch_size() frames. As VGGT's aggregator does: RGB in
  // [0, 1] resized to options.resolution (io/preprocess), normalised by the ImageNet mean/std
  // (0.485, 0.456, 0.406) / (0.229, 0.224, 0.225); then Pooling::Cls takes the output's
  // x_norm_clstoken, Pooling::MeanPatch the mean of x_norm_patchtokens. name() should carry
  // the model, pooling and resolution (e.g. "dinov2-vitl14-vggt-cls-224"), dim() = 1024.
  throw Error(options.weights.string() +
              ": DINOv2 embeddings need the VGGT model, which this build does not have yet; "
              "leave out --weights to use the weight-free embedding");
}

}  // namespace vge::select

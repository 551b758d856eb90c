#include "select/embedder.h"

#include "select/dino_embedder.h"
#include "select/weightfree_embedder.h"
#include "vggt_edge/error.h"

namespace vge::select {

const char* pooling_name(Pooling p) { return p == Pooling::Cls ? "cls" : "mean"; }

Pooling parse_pooling(const std::string& s) {
  if (s == "cls") return Pooling::Cls;
  if (s == "mean") return Pooling::MeanPatch;
  throw UsageError("--pooling " + s + ": expected 'cls' (the CLS token) or 'mean' (mean of patch tokens)");
}

std::unique_ptr<Embedder> make_embedder(const EmbedderOptions& options) {
  if (options.weights.empty()) return std::make_unique<WeightFreeEmbedder>();
  if (options.resolution < 14 || options.resolution % 14 != 0)
    throw UsageError("--embed-res " + std::to_string(options.resolution) +
                ": DINOv2 needs a multiple of its 14-pixel patch (224 or 518)");
  const model::VggtConfig cfg = options.config.empty() ? model::vggt_1b_config() : model::load_config(options.config);
  return std::make_unique<DinoEmbedder>(options.weights, cfg, options.pooling, options.resolution);
}

}  // namespace vge::select

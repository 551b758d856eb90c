#include "pipeline/vggt_run.h"

#include "model/checkpoint_spec.h"
#include "model/checkpoint_validate.h"
#include "runtime/recorder.h"

namespace vge::pipeline {

OpenedCheckpoint open_checkpoint(const std::filesystem::path& weights, const std::filesystem::path& config,
                                 const model::HeadSet& heads) {
  OpenedCheckpoint c;
  c.cfg = config.empty() ? model::vggt_1b_config() : model::load_config(config);
  if (!c.cfg.enabled_heads().contains(heads))
    throw UsageError("--heads " + heads.to_string() + ": the model config enables only " + c.cfg.enabled_heads().to_string());
  c.file = std::make_shared<io::SafetensorsFile>(weights);
  model::require_valid_checkpoint(*c.file, model::checkpoint_spec(c.cfg), heads);
  return c;
}

model::VggtOutputs run_vggt(model::Weights& weights, const model::VggtConfig& cfg, const model::HeadSet& heads,
                            const io::ImageBatch& batch, const model::Progress& progress,
                            const model::QueryPoints* queries) {
  Tensor images = Tensor::from_host(weights.ctx(), {batch.S, 3, batch.H, batch.W}, batch.images.data(), "images");
  model::Vggt vggt(weights, cfg, heads);
  Recorder rec(weights.ctx());
  return vggt.forward(rec, images, nullptr, progress, queries);
}

}  // namespace vge::pipeline

#pragma once
// The model steps every job that runs VGGT shares (reconstruct, sweep --weights):
// open a checkpoint and check it has every tensor the requested heads read, then
// run VGGT on one preprocessed batch.
#include <filesystem>
#include <memory>

#include "io/preprocess.h"
#include "io/safetensors.h"
#include "model/config.h"
#include "model/vggt.h"
#include "model/weights.h"

namespace vge::pipeline {

struct OpenedCheckpoint {
  model::VggtConfig cfg;
  std::shared_ptr<io::SafetensorsFile> file;
};

// config: model config.json, empty for VGGT-1B. Throws vge::Error when the config lacks
// one of `heads`, and model::CheckpointError listing every missing or mis-shaped tensor
// (a wrong --config shows as mis-shaped tensors) before any frame is read.
OpenedCheckpoint open_checkpoint(const std::filesystem::path& weights, const std::filesystem::path& config,
                                 const model::HeadSet& heads);

// The batch uploaded and VGGT's forward pass with `heads`, on the weights' device.
// queries: the track head's query points (required when heads.track).
model::VggtOutputs run_vggt(model::Weights& weights, const model::VggtConfig& cfg, const model::HeadSet& heads,
                            const io::ImageBatch& batch, const model::Progress& progress = {},
                            const model::QueryPoints* queries = nullptr);

}  // namespace vge::pipeline

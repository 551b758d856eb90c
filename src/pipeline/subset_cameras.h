#pragma once
// `sweep --weights`: VGGT's cameras for one subset of a posed dataset's frames, scored
// against the ground truth of those frames (eval::SubsetScorer). The checkpoint is
// opened and validated once, and its weights are kept on the device across subsets
// (or streamed per module, as reconstruct does when they do not fit). Each subset is
// preprocessed as reconstruct does (io/preprocess.h), in time order (VGGT's first
// frame is the reference), run with the camera head only (aggregator + camera head:
// a pose needs no depth or points), converted to camera-to-world poses
// (frame_geometry.h) and aligned to the ground truth with Sim(3) Umeyama, since
// VGGT's poses have no metric scale.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "eval/sweep.h"
#include "io/dataset.h"
#include "io/preprocess.h"
#include "pipeline/vggt_run.h"

namespace vge {
class Context;
}

namespace vge::pipeline {

struct SubsetCameraOptions {
  std::filesystem::path weights;  // an existing checkpoint (weights_locator.h finds it)
  std::filesystem::path config;   // empty: VGGT-1B
  io::PreprocessMode mode = io::PreprocessMode::Crop;
  int target_size = 518;          // as reconstruct --target-size
};

class SubsetCameraScorer {
 public:
  // pool: the sweep's frames, every one with ground truth. Throws vge::Error for a bad
  // target size, model::CheckpointError for a checkpoint without the camera head's
  // tensors. ctx: the device (null: a new Context with the default device choice).
  SubsetCameraScorer(std::vector<io::DatasetFrame> pool, const SubsetCameraOptions& options, Context* ctx = nullptr);
  ~SubsetCameraScorer();

  // chosen: ascending pool indices. EvalError when the subset has no ATE (eval::SubsetScorer).
  eval::SubsetAccuracy score(const std::vector<int>& chosen, const model::Progress& progress = {});

  const model::VggtConfig& config() const { return checkpoint_.cfg; }
  std::string device_name() const;
  bool streamed() const { return weights_->streaming(); }

 private:
  std::vector<io::DatasetFrame> pool_;
  SubsetCameraOptions options_;
  OpenedCheckpoint checkpoint_;
  std::unique_ptr<Context> owned_ctx_;
  std::unique_ptr<model::Weights> weights_;
};

}  // namespace vge::pipeline

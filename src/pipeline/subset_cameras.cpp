#include "pipeline/subset_cameras.h"

#include "eval/trajectory_metrics.h"
#include "eval/umeyama.h"
#include "pipeline/frame_geometry.h"
#include "runtime/context.h"

namespace vge::pipeline {

namespace {

const model::HeadSet kCameraOnly = {true, false, false, false};

}  // namespace

SubsetCameraScorer::SubsetCameraScorer(std::vector<io::DatasetFrame> pool, const SubsetCameraOptions& o, Context* ctx)
    : pool_(std::move(pool)), options_(o) {
  if (o.target_size < 14 || o.target_size % 14)
    throw UsageError("--target-size " + std::to_string(o.target_size) + ": must be a positive multiple of 14 (the patch size)");
  for (const auto& f : pool_)
    if (!f.gt) throw Error("internal: sweep frame " + f.image.string() + " has no ground truth");
  checkpoint_ = open_checkpoint(o.weights, o.config, kCameraOnly);
  if (!ctx) owned_ctx_ = std::make_unique<Context>();
  weights_ = std::make_unique<model::Weights>(ctx ? *ctx : *owned_ctx_, checkpoint_.file);
}

SubsetCameraScorer::~SubsetCameraScorer() = default;

std::string SubsetCameraScorer::device_name() const { return weights_->ctx().caps().name; }

eval::SubsetAccuracy SubsetCameraScorer::score(const std::vector<int>& chosen, const model::Progress& progress) {
  // Known before the model runs (a VGGT-1B run costs minutes on a CPU device).
  if (chosen.size() < 3)
    throw eval::EvalError("a Sim(3) alignment needs at least 3 cameras, got " + std::to_string(chosen.size()));
  std::vector<ChosenFrame> frames;
  std::vector<std::filesystem::path> paths;
  std::vector<io::CameraToWorld> gt;
  for (int i : chosen) {
    const auto& f = pool_.at(size_t(i));
    ChosenFrame c;
    c.index = i;
    c.name = f.image.string();
    c.image = f.image;
    c.export_name = f.image.filename().string();
    c.timestamp = f.timestamp;
    frames.push_back(std::move(c));
    paths.push_back(f.image);
    gt.push_back(*f.gt);
  }
  const io::ImageBatch batch = io::load_and_preprocess_images(paths, options_.mode, options_.target_size);
  const model::VggtOutputs out = run_vggt(*weights_, checkpoint_.cfg, kCameraOnly, batch, progress);
  std::vector<io::CameraToWorld> est;
  for (const auto& g : frame_geometry(out, batch, frames)) est.push_back(g.pose);

  const auto ate = eval::compute_ate(gt, est, eval::AlignMode::sim3);  // EvalError: no ATE for this subset
  std::vector<io::CameraToWorld> aligned;
  for (const auto& p : est) aligned.push_back(ate.alignment(p));
  const auto rpe = eval::compute_rpe(gt, aligned, 1);
  return {ate.stats.rmse, rpe.translation.rmse, rpe.rotation_deg.rmse};
}

}  // namespace vge::pipeline

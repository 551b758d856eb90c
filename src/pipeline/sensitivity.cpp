#include "pipeline/sensitivity.h"

#include <algorithm>
#include <chrono>
#include <set>

#include "eval/output_agreement.h"
#include "io/preprocess.h"
#include "pipeline/vggt_run.h"
#include "runtime/context.h"

namespace vge::pipeline {

namespace {

quant::OutputError output_error(const std::vector<float>& got, const std::vector<float>& want) {
  const eval::OutputAgreement a = eval::agreement(got, want);
  return {a.corr, a.rel_rmse};
}

// The outputs a group can move: a head's weights only that head's; everything else (the DINO
// encoder, the aggregator) all three.
model::HeadSet heads_moved_by(const std::string& group) {
  model::HeadSet h = model::HeadSet::none();
  if (group.starts_with("camera_head")) h.camera = true;
  else if (group.starts_with("depth_head")) h.depth = true;
  else if (group.starts_with("point_head")) h.point = true;
  else h.camera = h.depth = h.point = true;
  return h;
}

}  // namespace

bool measures(const SensitivityOptions& o, const std::string& group) {
  if (group.starts_with("track_head")) return false;
  return o.only.empty() ||
         std::any_of(o.only.begin(), o.only.end(), [&](const std::string& p) { return group.find(p) != std::string::npos; });
}

quant::SensitivityTable measure_sensitivity(const SensitivityOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.frames.empty()) throw UsageError("--measure-sensitivity: no calibration frames");
  model::HeadSet heads;  // camera, depth, point: the outputs the table scores
  heads.track = false;   // not run by the engine: its weights are left unmeasured (auto keeps them int8)
  const OpenedCheckpoint ck = open_checkpoint(o.weights, o.config, heads);
  if (quant::is_quantized_file(*ck.file))
    throw Error(o.weights.string() + ": already quantised: measure on the fp32 checkpoint");
  const io::ImageBatch batch = io::load_and_preprocess_images(o.frames, io::PreprocessMode::Crop, o.target_size);

  std::vector<io::TensorDecl> source;
  for (const auto& name : ck.file->names()) {
    const auto& info = ck.file->info(name);
    source.push_back({name, info.dtype.value_or(DType::F32), info.shape});
  }
  quant::SensitivityTable t;
  t.checkpoint = o.weights.filename().string();
  t.checkpoint_bytes = std::filesystem::file_size(o.weights);
  t.calibration = std::to_string(batch.S) + " frames at " + std::to_string(batch.W) + "x" + std::to_string(batch.H) +
                  " (" + o.frames.front().parent_path().string() + ")";
  t.group = o.quant.group;
  t.group8 = o.quant.group8;
  t.int8_mean = o.quant.int8_mean;
  t.int4_offset = o.quant.int4_offset;
  t.groups = quant::sensitivity_groups(source, o.quant, o.blocks_per_group);
  if (!o.only.empty()) {
    if (!o.update) throw UsageError("--groups: re-measuring some groups needs the table they go into");
    if (o.update->checkpoint_bytes != t.checkpoint_bytes || o.update->groups.size() != t.groups.size())
      throw Error("--groups: the existing table was measured on another checkpoint or grouping (--blocks-per-group): "
                  "measure every group again");
    for (size_t i = 0; i < t.groups.size(); ++i)
      if (o.update->groups[i].name != t.groups[i].name)
        throw Error("--groups: the existing table's groups differ (" + o.update->groups[i].name + " vs " +
                    t.groups[i].name + "): measure every group again");
    if (std::none_of(t.groups.begin(), t.groups.end(), [&](const auto& g) { return measures(o, g.name); }))
      throw UsageError("--groups: no group of the table matches");
  }

  Context ctx;
  size_t measured_groups = 0;
  for (const auto& g : t.groups) measured_groups += measures(o, g.name);
  const size_t total = 1 + measured_groups * o.precisions.size();
  size_t done = 0;
  // One forward with `precision` for the weights of `group` (none: the fp32 reference).
  auto forward = [&](const quant::SensitivityGroup* group, quant::Scheme precision, const model::HeadSet& run) {
    model::Weights w(ctx, ck.file);
    if (group) {
      const std::set<std::string> names(group->tensors.begin(), group->tensors.end());
      w.set_precision_override(
          [names, precision](const std::string& n) -> std::optional<quant::Scheme> {
            if (names.count(n)) return precision;
            return std::nullopt;
          },
          o.quant);
    }
    model::VggtOutputs out = run_vggt(w, ck.cfg, run, batch);
    if (o.progress)
      o.progress(++done, total, group ? group->name + " " + quant::scheme_name(precision) : std::string("fp32"));
    return out;
  };
  model::HeadSet needed = model::HeadSet::none();  // the reference: every head a measured group moves
  for (const auto& g : t.groups)
    if (measures(o, g.name)) {
      const model::HeadSet h = heads_moved_by(g.name);
      needed.camera |= h.camera, needed.depth |= h.depth, needed.point |= h.point;
    }
  const model::VggtOutputs ref = forward(nullptr, quant::Scheme::Int8, needed);
  // An output the group's forward did not compute did not move.
  auto error_of = [](const std::vector<float>& got, const std::vector<float>& want, bool ran) {
    return ran ? output_error(got, want) : quant::OutputError{};
  };
  for (auto& g : t.groups) {
    if (!measures(o, g.name)) continue;
    const model::HeadSet run = heads_moved_by(g.name);
    for (quant::Scheme p : o.precisions) {
      const model::VggtOutputs q = forward(&g, p, run);
      g.measured[p] = {error_of(q.depth, ref.depth, run.depth), error_of(q.world_points, ref.world_points, run.point),
                       error_of(q.pose_enc, ref.pose_enc, run.camera)};
    }
  }
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.only.empty()) return t;
  // Merge: the re-measured groups, with their calibration, into the existing table.
  quant::SensitivityTable merged = *o.update;
  for (size_t i = 0; i < t.groups.size(); ++i)
    if (measures(o, t.groups[i].name)) {
      merged.groups[i].measured = t.groups[i].measured;
      merged.groups[i].calibration = t.calibration;
    }
  merged.seconds += t.seconds;
  return merged;
}

}  // namespace vge::pipeline

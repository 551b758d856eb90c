#pragma once
// `vggt-edge quantize --measure-sensitivity`: how much each group of weights, quantised alone,
// moves VGGT's outputs (quant/auto_scheme.h has the table and what reads it). One fp32 forward
// on the calibration frames, then one forward per (group, precision) with that group quantised
// on the host as `quantize` would store it (model::Weights::set_precision_override) and every
// other weight fp32; depth, world_points and pose_enc are compared with the fp32 run
// (eval/output_agreement.h). Cost: (1 + groups × precisions) forwards at the calibration size;
// a head's group runs only that head (the other outputs cannot move: their error is zero), so at
// a large size the heads' groups cost little beside the aggregator's.
//
// `only`: measure just the groups whose name contains one of these (e.g. the camera head at the
// real input size, where a small calibration size mispredicts it) and merge them into `update`,
// an existing table of the same checkpoint and grouping; each re-measured group records its own
// calibration.
#include <filesystem>
#include <functional>
#include <vector>

#include "quant/auto_scheme.h"

namespace vge::pipeline {

struct SensitivityOptions {
  std::filesystem::path weights, config;   // an fp32 (or fp16) checkpoint; config empty: VGGT-1B
  std::vector<std::filesystem::path> frames;  // calibration images (a few)
  int target_size = 224;                   // their preprocessing size (crop mode, as infer)
  int64_t blocks_per_group = 4;            // stack blocks measured together (quant::sensitivity_group)
  std::vector<quant::Scheme> precisions = {quant::Scheme::Int4, quant::Scheme::Int8, quant::Scheme::Int8Group};
  quant::QuantizeOptions quant;            // group sizes, means, offsets, min_params (as quantize uses them)
  std::vector<std::string> only;           // empty: every group
  const quant::SensitivityTable* update = nullptr;  // with `only`: the table the new groups replace theirs in
  // After each forward: (forwards done, forwards total, what ran).
  std::function<void(size_t, size_t, const std::string&)> progress;
};

quant::SensitivityTable measure_sensitivity(const SensitivityOptions& o);

// Whether the pass measures this group: not the track head (the engine does not run it), and
// with `only`, a group whose name contains one of its pieces.
bool measures(const SensitivityOptions& o, const std::string& group);

}  // namespace vge::pipeline

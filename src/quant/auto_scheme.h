#pragma once
// `quantize --scheme auto --budget-gb B`: a precision per weight chosen from MEASURED
// sensitivities (pipeline/sensitivity.h runs the model; this is the host-only part):
//
// The table (`<checkpoint>.sensitivity.json`, written by `quantize --measure-sensitivity`):
// the quantisable weights in groups (a block of the DINO / aggregator / camera-trunk stacks, or
// `blocks_per_group` of them; a head module), and for each group and precision the error the
// model's outputs showed against fp32 when that group ALONE was in that precision:
// 1 − corr and relative RMSE of depth, world_points and pose_enc.
//
// The choice: a group's cost of precision p is score = Σ over the three outputs of (1 − corr),
// the quantity the targets are stated in, each output's term divided by that output's total
// with int8 everywhere (Σ over the groups), so that no output is left the worst against its
// target because its errors are small in absolute terms (pose_enc's are ~3× below depth's); for
// small, independent perturbations 1 − corr adds up across groups (≈ ½‖δ‖² / ‖x − x̄‖²). Every group starts at its smallest precision;
// then, while the file fits the budget, the upgrade with the largest score decrease per added
// byte is taken (a greedy multiple-choice knapsack). fp16 is taken as score 0 unless measured
// (its weight rounding, 2^-11, is ~100× below int8's). Each weight's `why` records its group's
// measured scores and the choice. A group the pass did not measure (the track head, which the
// engine does not run) takes options.scheme.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/safetensors_writer.h"
#include "quant/quantize_checkpoint.h"

namespace vge::quant {

struct OutputError {
  double corr = 1, rel_rmse = 0;
};

// One output set's agreement with fp32 when a group was quantised.
struct MeasuredError {
  OutputError depth, world_points, pose_enc;
  double score() const;  // Σ max(0, 1 − corr)
};

struct SensitivityGroup {
  std::string name;                  // e.g. "aggregator.frame_blocks.4-7"
  std::vector<std::string> tensors;  // the weights in it (official names)
  std::map<Scheme, MeasuredError> measured;
  std::string calibration;           // where it differs from the table's: re-measured with --groups
};

struct SensitivityTable {
  std::string checkpoint;       // the file name it was measured on
  uint64_t checkpoint_bytes = 0;  // its size (a stale table is refused)
  std::string calibration;      // what frames, at what size
  int64_t group = 64, group8 = 128;  // the int4 / int8g group sizes measured with
  bool int8_mean = true, int4_offset = true;
  double seconds = 0;           // what the pass took
  std::vector<SensitivityGroup> groups;
};

// `<checkpoint>.sensitivity.json` (next to the checkpoint).
std::filesystem::path sensitivity_path(const std::filesystem::path& checkpoint);
void write_sensitivity(const SensitivityTable& t, const std::filesystem::path& path, bool overwrite);
// Throws vge::Error naming the file for a missing, malformed or stale (other checkpoint) table.
SensitivityTable read_sensitivity(const std::filesystem::path& path, const std::filesystem::path& checkpoint);

// The group a weight is measured in: the prefix up to its first numeric component (a block of a
// stack, "aggregator.frame_blocks.7"), indices merged by `blocks_per_group` ("…frame_blocks.4-7");
// without a numeric component, its module at most three components deep
// ("depth_head.scratch.refinenet1", "depth_head.scratch.output_conv1").
std::string sensitivity_group(const std::string& name, int64_t blocks_per_group);
// The quantisable weights of `source` (quantize's rule) in groups, in checkpoint order.
std::vector<SensitivityGroup> sensitivity_groups(const std::vector<io::TensorDecl>& source, const QuantizeOptions& o,
                                                 int64_t blocks_per_group);

// Bytes a weight of this (PyTorch) shape takes in the file in precision p (fp32: as stored, `stored`).
uint64_t stored_bytes(const Shape& original, const std::string& name, Scheme p, const QuantizeOptions& o);

struct AutoPlan {
  std::map<std::string, TensorChoice> plan;  // every quantisable weight
  uint64_t tensor_bytes = 0;                 // the file's tensor bytes (the header comes on top)
  double predicted_score = 0;                // Σ of the chosen groups' (normalised) scores
  std::map<Scheme, int64_t> params;          // parameters per precision
};

// Throws vge::Error when even the smallest precisions exceed `budget_bytes` (saying what fits),
// or when a quantisable weight of `source` is in no group of the table.
AutoPlan choose_auto_plan(const SensitivityTable& t, const std::vector<io::TensorDecl>& source,
                          const QuantizeOptions& o, uint64_t budget_bytes);

}  // namespace vge::quant

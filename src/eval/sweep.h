#pragma once
// The frame-selection sweep without a model: every strategy x subset size x seed
// picks frames from the frames that have ground truth, and the subset is scored
// by its ground-truth coverage (eval/coverage.h). Deterministic strategies give
// the same subset for every seed (std 0); random ones are reported as mean +/- std.
// With the model (later) the same loop reports ATE per subset instead.
#include <filesystem>
#include <string>
#include <vector>

#include "eval/coverage.h"
#include "eval/subset_chooser.h"
#include "io/pose_conventions.h"

namespace vge::eval {

struct SweepConfig {
  std::vector<std::string> strategies;
  std::vector<int> sizes;
  int seeds = 5;
};

struct SweepCell {
  std::string strategy;
  int frames = 0;
  int runs = 0;
  Coverage mean, std;  // over the runs (population std)
};

struct SweepResult {
  int pool = 0;                    // frames with ground truth
  std::vector<SweepCell> cells;    // strategy-major, sizes ascending
  std::vector<int> skipped_sizes;  // larger than the pool
};

// EvalError for sizes < 1, seeds < 1, fewer than 2 poses, or an invalid selection.
SweepResult run_coverage_sweep(const std::vector<io::CameraToWorld>& poses, const SubsetChooser& choose,
                               const SweepConfig& config);

// results.csv: one row per cell, the dataset name in the first column.
void write_sweep_csv(const std::filesystem::path& file, const SweepResult& result, const std::string& dataset);
// A fixed-width table for the terminal.
std::string format_sweep_table(const SweepResult& result);
// coverage_radius.png and coverage_mean.png in `folder`.
void plot_sweep(const std::filesystem::path& folder, const SweepResult& result, const std::string& dataset);

}  // namespace vge::eval

#pragma once
// The frame-selection sweep: every strategy x subset size x seed picks frames from
// the frames that have ground truth, and the subset is scored by its ground-truth
// coverage (eval/coverage.h) and, given a SubsetScorer (`sweep --weights`: VGGT's
// cameras on those frames), by the model's accuracy on it. Deterministic strategies
// give the same subset for every seed (std 0); random ones are reported as mean +/- std.
#include <filesystem>
#include <functional>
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

// The model's accuracy on one subset, against the ground truth of its frames:
// ATE RMSE of the camera centres after Sim(3) alignment, and RPE between consecutive
// chosen frames (in time order) after the same alignment. Ground-truth units / degrees.
struct SubsetAccuracy {
  double ate_rmse = 0, rpe_trans_rmse = 0, rpe_rot_deg_rmse = 0;
};

// Scores `chosen` (ascending pool indices). Throws EvalError when the subset has no
// ATE (fewer than 3 frames, collinear cameras): the run is then left out of the
// cell's accuracy, with the reason kept. Any other exception ends the sweep.
using SubsetScorer = std::function<SubsetAccuracy(const std::vector<int>& chosen)>;
// Before each scorer call: `done` of `total` distinct subsets scored so far.
using SweepProgress = std::function<void(int done, int total, const std::vector<int>& chosen)>;

struct SweepCell {
  std::string strategy;
  int frames = 0;
  int runs = 0;
  Coverage mean, std;  // over the runs (population std)
  // With a scorer: over the runs that have an ATE (scored_runs of runs).
  int scored_runs = 0;
  SubsetAccuracy accuracy_mean, accuracy_std;
  std::string unscored_reason;  // the first run's EvalError when some run had no ATE
};

struct SweepResult {
  int pool = 0;                    // frames with ground truth
  std::vector<SweepCell> cells;    // strategy-major, sizes ascending
  std::vector<int> skipped_sizes;  // larger than the pool
  bool scored = false;             // a scorer ran: the cells have accuracy
  int scored_subsets = 0;          // distinct subsets the scorer was called on
};

// EvalError for sizes < 1, seeds < 1, fewer than 2 poses, or an invalid selection.
// The scorer is called once per distinct subset: the same frames give the same
// cameras (the model is deterministic), and deterministic strategies repeat their
// subset for every seed, so a sweep costs one model run per distinct subset only.
SweepResult run_sweep(const std::vector<io::CameraToWorld>& poses, const SubsetChooser& choose,
                      const SweepConfig& config, const SubsetScorer& score = {}, const SweepProgress& progress = {});
// The weight-free sweep: coverage only.
inline SweepResult run_coverage_sweep(const std::vector<io::CameraToWorld>& poses, const SubsetChooser& choose,
                                      const SweepConfig& config) {
  return run_sweep(poses, choose, config);
}

// results.csv: one row per cell, the dataset name in the first column; a scored
// sweep adds the accuracy columns (empty where no run of the cell had an ATE).
void write_sweep_csv(const std::filesystem::path& file, const SweepResult& result, const std::string& dataset);
// A fixed-width table for the terminal.
std::string format_sweep_table(const SweepResult& result);
// coverage_radius.png and coverage_mean.png in `folder`; a scored sweep adds
// ate_vs_frames.png (ATE RMSE vs the number of frames, one line per strategy) when
// some cell has an ATE.
// Returns the file names written.
std::vector<std::string> plot_sweep(const std::filesystem::path& folder, const SweepResult& result,
                                    const std::string& dataset);

}  // namespace vge::eval

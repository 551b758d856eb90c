#include "eval/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "eval/plots.h"
#include "eval/umeyama.h"
#include "io/atomic_file.h"
#include "vggt_edge/interrupt.h"

namespace vge::eval {

namespace {

// The Coverage fields, so mean/std/CSV/table loop over them in one place.
struct Field {
  const char* name;
  double Coverage::*member;
};
constexpr Field kFields[] = {
    {"pose_radius", &Coverage::pose_radius},
    {"pose_mean", &Coverage::pose_mean},
    {"position_radius", &Coverage::position_radius},
    {"position_radius_rel", &Coverage::position_radius_rel},
    {"rotation_radius_deg", &Coverage::rotation_radius_deg},
};

// The SubsetAccuracy fields, likewise.
struct AccuracyField {
  const char* name;
  double SubsetAccuracy::*member;
};
constexpr AccuracyField kAccuracyFields[] = {
    {"ate_rmse", &SubsetAccuracy::ate_rmse},
    {"rpe_trans_rmse", &SubsetAccuracy::rpe_trans_rmse},
    {"rpe_rot_deg_rmse", &SubsetAccuracy::rpe_rot_deg_rmse},
};

// Mean and population std of one field over the runs.
template <class Run, class Member>
void mean_std(const std::vector<Run>& runs, Member m, double& mean, double& std) {
  double sum = 0, sq = 0;
  for (const auto& r : runs) sum += r.*m;
  mean = sum / double(runs.size());
  for (const auto& r : runs) sq += (r.*m - mean) * (r.*m - mean);
  std = std::sqrt(sq / double(runs.size()));
}

// A subset's score, or why it has none.
struct Scored {
  std::optional<SubsetAccuracy> accuracy;
  std::string why_not;
};

void validate_selection(const std::vector<int>& chosen, int n, int k, const std::string& strategy) {
  std::set<int> distinct(chosen.begin(), chosen.end());
  if (int(chosen.size()) != k || int(distinct.size()) != k || *distinct.begin() < 0 || *distinct.rbegin() >= n)
    throw EvalError("strategy '" + strategy + "' returned " + std::to_string(chosen.size()) +
                    " frames for k = " + std::to_string(k) + " (expected k distinct frames of " + std::to_string(n) + ")");
}

}  // namespace

SweepResult run_sweep(const std::vector<io::CameraToWorld>& poses, const SubsetChooser& choose,
                      const SweepConfig& config, const SubsetScorer& score, const SweepProgress& progress) {
  if (poses.size() < 2) throw EvalError("sweep needs at least 2 frames with ground truth, got " + std::to_string(poses.size()));
  if (config.seeds < 1) throw EvalError("sweep needs --seeds >= 1");
  SweepResult result;
  result.pool = int(poses.size());
  result.scored = bool(score);
  std::vector<int> sizes = config.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  for (int k : sizes) {
    if (k < 1) throw EvalError("sweep sizes must be >= 1, got " + std::to_string(k));
    if (k > result.pool) result.skipped_sizes.push_back(k);
  }
  // Every selection first (cheap, and a broken strategy fails before any model run),
  // then the scorer once per distinct subset, so progress knows the total.
  std::vector<std::vector<std::vector<int>>> subsets;  // [cell][seed], ascending indices
  for (const auto& strategy : config.strategies)
    for (int k : sizes) {
      if (k > result.pool) continue;
      SweepCell cell;
      cell.strategy = strategy;
      cell.frames = k;
      std::vector<Coverage> runs;
      auto& cell_subsets = subsets.emplace_back();
      for (int s = 0; s < config.seeds; ++s) {
        auto chosen = choose(strategy, result.pool, k, uint64_t(s));
        validate_selection(chosen, result.pool, k, strategy);
        runs.push_back(subset_coverage(poses, chosen));
        std::sort(chosen.begin(), chosen.end());
        cell_subsets.push_back(std::move(chosen));
      }
      cell.runs = int(runs.size());
      for (const auto& f : kFields) mean_std(runs, f.member, cell.mean.*f.member, cell.std.*f.member);
      result.cells.push_back(cell);
    }
  if (!score) return result;

  std::map<std::vector<int>, Scored> scores;
  std::vector<const std::vector<int>*> order;  // first appearance: progress follows the table
  for (const auto& cell_subsets : subsets)
    for (const auto& chosen : cell_subsets)
      if (scores.emplace(chosen, Scored{}).second) order.push_back(&chosen);
  result.scored_subsets = int(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    throw_if_stopped("sweep run " + std::to_string(i + 1) + "/" + std::to_string(order.size()));
    if (progress) progress(int(i), int(order.size()), *order[i]);
    auto& s = scores[*order[i]];
    try {
      s.accuracy = score(*order[i]);
    } catch (const EvalError& e) {
      s.why_not = e.what();
    }
  }
  for (size_t c = 0; c < result.cells.size(); ++c) {
    auto& cell = result.cells[c];
    std::vector<SubsetAccuracy> runs;
    for (const auto& chosen : subsets[c]) {
      const auto& s = scores[chosen];
      if (s.accuracy) runs.push_back(*s.accuracy);
      else if (cell.unscored_reason.empty()) cell.unscored_reason = s.why_not;
    }
    cell.scored_runs = int(runs.size());
    if (runs.empty()) continue;
    for (const auto& f : kAccuracyFields)
      mean_std(runs, f.member, cell.accuracy_mean.*f.member, cell.accuracy_std.*f.member);
  }
  return result;
}

void write_sweep_csv(const std::filesystem::path& file, const SweepResult& result, const std::string& dataset) {
  std::string csv = "dataset,strategy,frames,pool,runs";
  for (const auto& f : kFields) csv += std::string(",") + f.name + "_mean," + f.name + "_std";
  if (result.scored) {
    csv += ",ate_runs";
    for (const auto& f : kAccuracyFields) csv += std::string(",") + f.name + "_mean," + f.name + "_std";
  }
  csv += "\n";
  char buf[64];
  for (const auto& c : result.cells) {
    csv += dataset + "," + c.strategy + "," + std::to_string(c.frames) + "," + std::to_string(result.pool) + "," +
           std::to_string(c.runs);
    for (const auto& f : kFields) {
      std::snprintf(buf, sizeof buf, ",%.6f,%.6f", c.mean.*f.member, c.std.*f.member);
      csv += buf;
    }
    if (result.scored) {
      csv += "," + std::to_string(c.scored_runs);
      for (const auto& f : kAccuracyFields) {
        if (c.scored_runs) std::snprintf(buf, sizeof buf, ",%.6f,%.6f", c.accuracy_mean.*f.member, c.accuracy_std.*f.member);
        else std::snprintf(buf, sizeof buf, ",,");
        csv += buf;
      }
    }
    csv += "\n";
  }
  io::write_file_atomic(file, csv);
}

std::string format_sweep_table(const SweepResult& result) {
  std::string s;
  char buf[256];
  const char* ate_head = result.scored ? "  ATE RMSE" : "";
  const char* ate_unit = result.scored ? "  (gt units)" : "";
  const char* row = result.scored ? "%-9s %6s  %-17s  %-17s  %-17s  %-15s%s\n" : "%-9s %6s  %-17s  %-17s  %-17s  %s%s\n";
  std::snprintf(buf, sizeof buf, row, "strategy", "frames", "pose radius", "pose mean dist", "position radius",
                "rotation radius", ate_head);
  s += buf;
  std::snprintf(buf, sizeof buf, row, "", "", "(unitless)", "(unitless)", "(x diameter)", "(deg)", ate_unit);
  s += buf;
  for (const auto& c : result.cells) {
    // Padded only when the ATE column follows.
    std::snprintf(buf, sizeof buf,
                  result.scored ? "%-9s %6d  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %6.2f +- %-5.2f"
                                : "%-9s %6d  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %7.2f +- %.2f",
                  c.strategy.c_str(), c.frames, c.mean.pose_radius, c.std.pose_radius, c.mean.pose_mean,
                  c.std.pose_mean, c.mean.position_radius_rel, c.std.position_radius_rel, c.mean.rotation_radius_deg,
                  c.std.rotation_radius_deg);
    s += buf;
    if (result.scored && c.scored_runs)
      std::snprintf(buf, sizeof buf, "  %7.4f +- %.4f%s", c.accuracy_mean.ate_rmse, c.accuracy_std.ate_rmse,
                    c.scored_runs < c.runs ? " (some runs without ATE)" : "");
    else if (result.scored)
      std::snprintf(buf, sizeof buf, "  -  (%s)", c.unscored_reason.c_str());
    else buf[0] = 0;
    s += buf;
    s += "\n";
  }
  return s;
}

std::vector<std::string> plot_sweep(const std::filesystem::path& folder, const SweepResult& result,
                                    const std::string& dataset) {
  std::vector<std::string> order;
  for (const auto& c : result.cells)
    if (std::find(order.begin(), order.end(), c.strategy) == order.end()) order.push_back(c.strategy);
  // One curve per strategy over the cells that have `value`.
  const auto curves = [&](auto value, auto spread, bool scored_only) {
    std::vector<StrategyCurve> out;
    for (const auto& name : order) {
      StrategyCurve curve{name, {}, {}, {}};
      for (const auto& c : result.cells)
        if (c.strategy == name && (!scored_only || c.scored_runs)) {
          curve.frames.push_back(c.frames);
          curve.mean.push_back(value(c));
          curve.std.push_back(spread(c));
        }
      out.push_back(std::move(curve));
    }
    return out;
  };
  const auto coverage = [&](double Coverage::*m) {
    return curves([m](const SweepCell& c) { return c.mean.*m; }, [m](const SweepCell& c) { return c.std.*m; }, false);
  };
  plot_metric_vs_frames(folder / "coverage_radius.png", coverage(&Coverage::pose_radius),
                        dataset + ": covering radius of the selected cameras (lower is better)",
                        "pose-space covering radius");
  plot_metric_vs_frames(folder / "coverage_mean.png", coverage(&Coverage::pose_mean),
                        dataset + ": mean distance to the nearest selected camera", "mean pose-space distance");
  std::vector<std::string> files = {"coverage_radius.png", "coverage_mean.png"};
  if (!result.scored) return files;
  auto ate = curves([](const SweepCell& c) { return c.accuracy_mean.ate_rmse; },
                    [](const SweepCell& c) { return c.accuracy_std.ate_rmse; }, true);
  std::erase_if(ate, [](const StrategyCurve& c) { return c.frames.empty(); });
  if (ate.empty()) return files;  // no subset had an ATE (sizes below 3): nothing to draw
  plot_metric_vs_frames(folder / "ate_vs_frames.png", ate,
                        dataset + ": VGGT camera ATE RMSE after Sim(3) alignment (lower is better)",
                        "ATE RMSE (ground-truth units)");
  files.push_back("ate_vs_frames.png");
  return files;
}

}  // namespace vge::eval

#include "eval/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "eval/plots.h"
#include "eval/umeyama.h"
#include "io/atomic_file.h"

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

void validate_selection(const std::vector<int>& chosen, int n, int k, const std::string& strategy) {
  std::set<int> distinct(chosen.begin(), chosen.end());
  if (int(chosen.size()) != k || int(distinct.size()) != k || *distinct.begin() < 0 || *distinct.rbegin() >= n)
    throw EvalError("strategy '" + strategy + "' returned " + std::to_string(chosen.size()) +
                    " frames for k = " + std::to_string(k) + " (expected k distinct frames of " + std::to_string(n) + ")");
}

}  // namespace

SweepResult run_coverage_sweep(const std::vector<io::CameraToWorld>& poses, const SubsetChooser& choose,
                               const SweepConfig& config) {
  if (poses.size() < 2) throw EvalError("sweep needs at least 2 frames with ground truth, got " + std::to_string(poses.size()));
  if (config.seeds < 1) throw EvalError("sweep needs --seeds >= 1");
  SweepResult result;
  result.pool = int(poses.size());
  std::vector<int> sizes = config.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  for (int k : sizes) {
    if (k < 1) throw EvalError("sweep sizes must be >= 1, got " + std::to_string(k));
    if (k > result.pool) result.skipped_sizes.push_back(k);
  }
  for (const auto& strategy : config.strategies)
    for (int k : sizes) {
      if (k > result.pool) continue;
      SweepCell cell;
      cell.strategy = strategy;
      cell.frames = k;
      std::vector<Coverage> runs;
      for (int s = 0; s < config.seeds; ++s) {
        const auto chosen = choose(strategy, result.pool, k, uint64_t(s));
        validate_selection(chosen, result.pool, k, strategy);
        runs.push_back(subset_coverage(poses, chosen));
      }
      cell.runs = int(runs.size());
      for (const auto& f : kFields) {
        double sum = 0, sq = 0;
        for (const auto& r : runs) sum += r.*f.member;
        const double mean = sum / double(runs.size());
        for (const auto& r : runs) sq += (r.*f.member - mean) * (r.*f.member - mean);
        cell.mean.*f.member = mean;
        cell.std.*f.member = std::sqrt(sq / double(runs.size()));
      }
      result.cells.push_back(cell);
    }
  return result;
}

void write_sweep_csv(const std::filesystem::path& file, const SweepResult& result, const std::string& dataset) {
  std::string csv = "dataset,strategy,frames,pool,runs";
  for (const auto& f : kFields) csv += std::string(",") + f.name + "_mean," + f.name + "_std";
  csv += "\n";
  char buf[64];
  for (const auto& c : result.cells) {
    csv += dataset + "," + c.strategy + "," + std::to_string(c.frames) + "," + std::to_string(result.pool) + "," +
           std::to_string(c.runs);
    for (const auto& f : kFields) {
      std::snprintf(buf, sizeof buf, ",%.6f,%.6f", c.mean.*f.member, c.std.*f.member);
      csv += buf;
    }
    csv += "\n";
  }
  io::write_file_atomic(file, csv);
}

std::string format_sweep_table(const SweepResult& result) {
  std::string s;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-9s %6s  %-17s  %-17s  %-17s  %s\n", "strategy", "frames", "pose radius",
                "pose mean dist", "position radius", "rotation radius");
  s += buf;
  std::snprintf(buf, sizeof buf, "%-9s %6s  %-17s  %-17s  %-17s  %s\n", "", "", "(unitless)", "(unitless)",
                "(x diameter)", "(deg)");
  s += buf;
  for (const auto& c : result.cells) {
    std::snprintf(buf, sizeof buf, "%-9s %6d  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %7.4f +- %-6.4f  %7.2f +- %.2f\n",
                  c.strategy.c_str(), c.frames, c.mean.pose_radius, c.std.pose_radius, c.mean.pose_mean,
                  c.std.pose_mean, c.mean.position_radius_rel, c.std.position_radius_rel, c.mean.rotation_radius_deg,
                  c.std.rotation_radius_deg);
    s += buf;
  }
  return s;
}

void plot_sweep(const std::filesystem::path& folder, const SweepResult& result, const std::string& dataset) {
  std::vector<std::string> order;
  for (const auto& c : result.cells)
    if (std::find(order.begin(), order.end(), c.strategy) == order.end()) order.push_back(c.strategy);
  const auto curves = [&](double Coverage::*m) {
    std::vector<StrategyCurve> out;
    for (const auto& name : order) {
      StrategyCurve curve{name, {}, {}, {}};
      for (const auto& c : result.cells)
        if (c.strategy == name) {
          curve.frames.push_back(c.frames);
          curve.mean.push_back(c.mean.*m);
          curve.std.push_back(c.std.*m);
        }
      out.push_back(std::move(curve));
    }
    return out;
  };
  plot_metric_vs_frames(folder / "coverage_radius.png", curves(&Coverage::pose_radius),
                        dataset + ": covering radius of the selected cameras (lower is better)",
                        "pose-space covering radius");
  plot_metric_vs_frames(folder / "coverage_mean.png", curves(&Coverage::pose_mean),
                        dataset + ": mean distance to the nearest selected camera", "mean pose-space distance");
}

}  // namespace vge::eval

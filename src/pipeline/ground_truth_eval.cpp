#include "pipeline/ground_truth_eval.h"

#include <cstdio>
#include <map>

#include "eval/plots.h"
#include "eval/pose_auc.h"
#include "eval/trajectory_metrics.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/trajectory.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

nlohmann::json stats_json(const eval::ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

std::string key(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

}  // namespace

std::optional<fs::path> ground_truth_root(const fs::path& input) {
  std::error_code ec;
  fs::path root;
  if (fs::is_directory(input, ec) && fs::exists(input / "rgb.txt", ec)) root = input;
  else if (input.filename() == "rgb.txt" && fs::is_regular_file(input, ec)) root = input.parent_path();
  else return std::nullopt;
  if (root.empty()) root = ".";
  if (!fs::is_regular_file(root / "groundtruth.txt", ec)) return std::nullopt;
  return root;
}

nlohmann::json evaluate_against_ground_truth(const fs::path& root, const std::vector<ChosenFrame>& chosen,
                                             const std::vector<FrameGeometry>& frames, const fs::path& folder,
                                             std::vector<std::string>& files, const io::WarningSink& warn) {
  const io::Dataset ds = io::open_dataset(root);
  std::map<std::string, const io::DatasetFrame*> by_path;
  for (const auto& f : ds.frames) by_path[key(f.image)] = &f;

  std::vector<io::CameraToWorld> gt, est;
  io::Trajectory gt_traj;
  nlohmann::json without = nlohmann::json::array();
  for (size_t i = 0; i < chosen.size(); ++i) {
    const auto it = by_path.find(key(chosen[i].image));
    if (it == by_path.end() || !it->second->gt) {
      without.push_back(chosen[i].export_name);
      continue;
    }
    gt.push_back(*it->second->gt);
    est.push_back(frames[i].pose);
    gt_traj.push_back(it->second->timestamp, *it->second->gt);
  }
  nlohmann::json j{{"dataset", root.string()},
                   {"frames", chosen.size()},
                   {"frames_with_ground_truth", gt.size()},
                   {"frames_without_ground_truth", without}};
  if (!gt_traj.empty()) {
    io::write_tum_trajectory(folder / "groundtruth.tum", gt_traj, false);
    files.push_back("groundtruth.tum");
  }
  if (gt.size() >= 2) {
    std::vector<io::WorldToCamera> gt_w2c, est_w2c;
    for (size_t i = 0; i < gt.size(); ++i) {
      gt_w2c.push_back(io::to_world_to_camera(gt[i]));
      est_w2c.push_back(io::to_world_to_camera(est[i]));
    }
    const auto auc = eval::pose_accuracy(gt_w2c, est_w2c);
    j["pose_auc"] = {{"pairs", auc.pairs}, {"auc30", auc.auc30}, {"auc15", auc.auc15}, {"auc5", auc.auc5},
                     {"auc3", auc.auc3},   {"rra5", auc.rra5},   {"rta5", auc.rta5},   {"rra30", auc.rra30},
                     {"rta30", auc.rta30}};
  }
  try {
    const auto ate = eval::compute_ate(gt, est, eval::AlignMode::sim3);
    const auto& R = ate.alignment.R;
    j["alignment"] = {{"mode", "sim3"},
                      {"scale", ate.alignment.scale},
                      {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                      {"translation", {ate.alignment.t.x(), ate.alignment.t.y(), ate.alignment.t.z()}}};
    j["ate"] = stats_json(ate.stats);
    std::vector<io::CameraToWorld> aligned;
    for (const auto& p : est) aligned.push_back(ate.alignment(p));
    char title[160];
    std::snprintf(title, sizeof title, "Trajectory (XY): ground truth vs Sim(3)-aligned VGGT, ATE RMSE %.4f m",
                  ate.stats.rmse);
    eval::plot_trajectory_xy(folder / "trajectory_plot.png", eval::centres(gt), eval::centres(aligned), title);
    files.push_back("trajectory_plot.png");
    j["plot"] = "trajectory_plot.png";
  } catch (const eval::EvalError& e) {
    // Too few frames or a degenerate (collinear) set: a result to report, not a failure.
    j["ate"] = nullptr;
    j["ate_unavailable"] = e.what();
    if (warn) warn(std::string("no ATE: ") + e.what());
  }
  io::write_file_atomic(folder / "eval.json", j.dump(2) + "\n", false);
  files.push_back("eval.json");
  return j;
}

}  // namespace vge::pipeline

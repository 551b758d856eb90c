// `vggt-edge eval --gt GT --est EST [--align sim3|se3|none] [--max-dt S] [--json]`:
// trajectory accuracy of an estimate against ground truth. Each input is a TUM
// trajectory file or a COLMAP text model folder (eval/pose_pairs.h). Reports ATE
// (as evo_ape: -a = se3, -a --correct_scale = sim3), RPE and VGGT's pose AUC.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.h"
#include "eval/plots.h"
#include "eval/pose_auc.h"
#include "eval/pose_pairs.h"
#include "eval/trajectory_metrics.h"
#include "io/output_rule.h"
#include "io/trajectory.h"

namespace vge::cli {

namespace {

struct EvalArgs {
  std::string gt, est, align = "sim3", plot, aligned_out;
  double max_dt = 0.02;
  bool interpolate = false, json = false, overwrite = false;
  int rpe_delta = 1;
};

nlohmann::json stats_json(const eval::ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

void print_stats(const char* what, const eval::ErrorStats& s, const char* unit) {
  std::printf("%-22s rmse %.6f  mean %.6f  median %.6f  std %.6f  min %.6f  max %.6f%s%s\n", what, s.rmse, s.mean,
              s.median, s.std, s.min, s.max, *unit ? " " : "", unit);
}

void run(const EvalArgs& a) {
  io::note_input(a.gt);
  io::note_input(a.est);
  // Before any work: a refused output path fails at once (and again when written).
  if (!a.plot.empty()) io::check_output(a.plot, a.overwrite, "--plot");
  if (!a.aligned_out.empty()) io::check_output(a.aligned_out, a.overwrite, "--aligned-out");
  const auto mode = eval::parse_align_mode(a.align);
  const auto pairs = eval::load_pose_pairs(a.gt, a.est, io::AssociationOptions{a.max_dt, a.interpolate});
  const auto ate = eval::compute_ate(pairs.gt, pairs.est, mode);

  std::vector<io::CameraToWorld> aligned;
  for (const auto& p : pairs.est) aligned.push_back(ate.alignment(p));
  const bool has_rpe = pairs.gt.size() > size_t(a.rpe_delta);
  const auto rpe = has_rpe ? eval::compute_rpe(pairs.gt, aligned, a.rpe_delta) : eval::RpeResult{};
  std::vector<io::WorldToCamera> gt_w2c, est_w2c;
  for (size_t i = 0; i < pairs.gt.size(); ++i) {
    gt_w2c.push_back(io::to_world_to_camera(pairs.gt[i]));
    est_w2c.push_back(io::to_world_to_camera(pairs.est[i]));
  }
  const bool has_auc = pairs.gt.size() >= 2;
  const auto auc = has_auc ? eval::pose_accuracy(gt_w2c, est_w2c) : eval::PoseAccuracy{};

  if (!a.plot.empty()) {
    char title[160];
    std::snprintf(title, sizeof title, "Trajectory (XY): ground truth vs %s-aligned estimate, ATE RMSE %.4f",
                  eval::align_mode_name(mode), ate.stats.rmse);
    eval::plot_trajectory_xy(a.plot, eval::centres(pairs.gt), eval::centres(aligned), title, "m", a.overwrite);
  }
  if (!a.aligned_out.empty()) {
    io::Trajectory t;
    for (size_t i = 0; i < aligned.size(); ++i) t.push_back(pairs.stamps[i], aligned[i]);
    io::write_tum_trajectory(a.aligned_out, t, a.overwrite);
  }

  const auto& R = ate.alignment.R;
  if (a.json) {
    nlohmann::json out;
    out["gt"] = {{"path", a.gt}, {"poses", pairs.gt_total}};
    out["est"] = {{"path", a.est}, {"poses", pairs.est_total}};
    out["paired"] = {{"count", pairs.gt.size()}, {"by", pairs.paired_by}};
    out["alignment"] = {{"mode", eval::align_mode_name(mode)},
                        {"scale", ate.alignment.scale},
                        {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                        {"translation", {ate.alignment.t.x(), ate.alignment.t.y(), ate.alignment.t.z()}}};
    out["ate"] = stats_json(ate.stats);
    if (has_rpe)
      out["rpe"] = {{"delta_frames", rpe.delta},
                    {"translation", stats_json(rpe.translation)},
                    {"rotation_deg", stats_json(rpe.rotation_deg)}};
    if (has_auc)
      out["pose_auc"] = {{"pairs", auc.pairs}, {"auc30", auc.auc30}, {"auc15", auc.auc15}, {"auc5", auc.auc5},
                         {"auc3", auc.auc3},   {"rra5", auc.rra5},   {"rta5", auc.rta5},   {"rra15", auc.rra15},
                         {"rta15", auc.rta15}, {"rra30", auc.rra30}, {"rta30", auc.rta30}};
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::printf("ground truth: %s (%zu poses)\nestimate:     %s (%zu poses)\n", a.gt.c_str(), pairs.gt_total,
              a.est.c_str(), pairs.est_total);
  std::printf("paired:       %zu poses by %s\n", pairs.gt.size(), pairs.paired_by.c_str());
  std::printf("alignment:    %s, scale %.6f\n", eval::align_mode_name(mode), ate.alignment.scale);
  // Translations are in the ground truth's unit (metres for TUM / ETH3D / KITTI / COLMAP from a
  // metric capture); the estimate is brought into it by the alignment.
  print_stats("ATE (translation)", ate.stats, "(ground-truth units, m for TUM/ETH3D)");
  if (has_rpe) {
    char what[64];
    std::snprintf(what, sizeof what, "RPE trans (delta %d)", rpe.delta);
    print_stats(what, rpe.translation, "(ground-truth units)");
    std::snprintf(what, sizeof what, "RPE rot (delta %d)", rpe.delta);
    print_stats(what, rpe.rotation_deg, "deg");
  }
  if (has_auc)
    std::printf("pose AUC:     @30 %.4f  @15 %.4f  @5 %.4f  @3 %.4f  (RRA@5 %.4f RTA@5 %.4f, RRA@30 %.4f RTA@30 %.4f, "
                "%zu pairs)\n",
                auc.auc30, auc.auc15, auc.auc5, auc.auc3, auc.rra5, auc.rta5, auc.rra30, auc.rta30, auc.pairs);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Trajectory accuracy (ATE, RPE, pose AUC) of an estimate vs ground truth");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--gt", a->gt, "ground truth: TUM trajectory file or COLMAP text model folder")->required();
  cmd->add_option("--est", a->est, "estimate: TUM trajectory file or COLMAP text model folder")->required();
  cmd->add_option("--align", a->align, "alignment before ATE: sim3 (evo -a --correct_scale), se3 (evo -a), none")
      ->check(CLI::IsMember({"sim3", "se3", "none"}))
      ->capture_default_str();
  cmd->add_option("--max-dt", a->max_dt,
                  "timestamp association window in seconds (the TUM tools' 0.02; evo uses 0.01)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--interpolate", a->interpolate,
                "interpolate the ground truth at the estimate's stamps (samples at most --max-dt apart)");
  cmd->add_option("--rpe-delta", a->rpe_delta, "RPE frame delta")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--plot", a->plot, "write the XY trajectory plot (PNG)");
  cmd->add_option("--aligned-out", a->aligned_out, "write the aligned estimate (TUM trajectory)");
  cmd->add_flag("--overwrite", a->overwrite, "replace existing --plot / --aligned-out files (never an input)");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { run(*a); });
}

}  // namespace vge::cli

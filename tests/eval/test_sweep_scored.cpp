// The sweep with a subset scorer (what `sweep --weights` plugs VGGT into): one scorer call
// per distinct subset, accuracy as mean +- std over the seeds, runs without an ATE left
// out with their reason, and the extra CSV columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "eval/sweep.h"
#include "eval/umeyama.h"
#include "eval_test_util.h"

namespace vge::test {
namespace {

io::CameraToWorld at(double x) {
  io::CameraToWorld p;
  p.T.translation() = Eigen::Vector3d(x, 0, 0);
  return p;
}

// "fixed": frames 0..k-1 for every seed; "moving": shifted by the seed.
const eval::SubsetChooser kChooser = [](const std::string& s, int n, int k, uint64_t seed) {
  std::vector<int> v;
  for (int i = 0; i < k; ++i) v.push_back(s == "fixed" ? i : (i + int(seed)) % n);
  return v;
};

TEST(EvalSweepScored, OneScoreCallPerDistinctSubsetMeanAndStdOverSeeds) {
  std::vector<io::CameraToWorld> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(at(i));
  std::map<std::vector<int>, int> calls;
  const eval::SubsetScorer score = [&](const std::vector<int>& chosen) {
    ++calls[chosen];
    EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
    if (chosen.size() < 3) throw eval::EvalError("alignment needs at least 3");
    return eval::SubsetAccuracy{double(chosen.front()), 1.0, 2.0};  // ATE = first frame
  };
  std::vector<int> progress_done;
  const eval::SweepProgress progress = [&](int done, int total, const std::vector<int>&) {
    progress_done.push_back(done);
    EXPECT_EQ(total, 6);
  };
  const auto r = eval::run_sweep(poses, kChooser, {{"fixed", "moving"}, {2, 4}, 3}, score, progress);
  ASSERT_TRUE(r.scored);
  // fixed: {0,1}, {0..3}; moving: 3 seeds x 2 sizes, seed 0 equal to fixed's subsets.
  EXPECT_EQ(r.scored_subsets, 6);
  EXPECT_EQ(calls.size(), 6u);
  for (const auto& [subset, n] : calls) EXPECT_EQ(n, 1);
  EXPECT_EQ(progress_done, (std::vector<int>{0, 1, 2, 3, 4, 5}));

  ASSERT_EQ(r.cells.size(), 4u);
  EXPECT_EQ(r.cells[0].scored_runs, 0);  // fixed, 2 frames
  EXPECT_NE(r.cells[0].unscored_reason.find("at least 3"), std::string::npos);
  EXPECT_EQ(r.cells[1].scored_runs, 3);  // fixed, 4 frames
  EXPECT_EQ(r.cells[1].accuracy_mean.ate_rmse, 0.0);
  EXPECT_EQ(r.cells[1].accuracy_std.ate_rmse, 0.0);
  EXPECT_EQ(r.cells[3].scored_runs, 3);  // moving, 4 frames: ATE 0, 1, 2
  EXPECT_NEAR(r.cells[3].accuracy_mean.ate_rmse, 1.0, 1e-15);
  EXPECT_NEAR(r.cells[3].accuracy_std.ate_rmse, std::sqrt(2.0 / 3.0), 1e-15);
  EXPECT_EQ(r.cells[3].accuracy_mean.rpe_rot_deg_rmse, 2.0);

  TempDir dir;
  eval::write_sweep_csv(dir / "results.csv", r, "line10");
  const std::string csv = read_text(dir / "results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find(",rotation_radius_deg_std,ate_runs,ate_rmse_mean,ate_rmse_std,rpe_trans_rmse_mean,"
                        "rpe_trans_rmse_std,rpe_rot_deg_rmse_mean,rpe_rot_deg_rmse_std"),
            std::string::npos) << header;
  EXPECT_NE(csv.find(",0,,,,,,\nline10,fixed,4,"), std::string::npos) << csv;  // no ATE: empty fields
  EXPECT_NE(csv.find(",3,1.000000,0.816497,1.000000,0.000000,2.000000,0.000000\n"), std::string::npos) << csv;
  const auto files = eval::plot_sweep(dir.path(), r, "line10");
  EXPECT_EQ(files.back(), "ate_vs_frames.png");
  EXPECT_GT(std::filesystem::file_size(dir / "ate_vs_frames.png"), 1000u);
  EXPECT_NE(eval::format_sweep_table(r).find("ATE RMSE"), std::string::npos);
}

TEST(EvalSweepScored, NoSubsetWithAnAteWritesNoAtePlot) {
  std::vector<io::CameraToWorld> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(at(i));
  const eval::SubsetScorer never = [](const std::vector<int>&) -> eval::SubsetAccuracy {
    throw eval::EvalError("alignment needs at least 3");
  };
  const auto r = eval::run_sweep(poses, kChooser, {{"fixed"}, {2}, 1}, never);
  EXPECT_EQ(r.cells.at(0).scored_runs, 0);
  TempDir dir;
  EXPECT_EQ(eval::plot_sweep(dir.path(), r, "line5").size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir / "ate_vs_frames.png"));
}

TEST(EvalSweepScored, WithoutScorerNoAccuracyColumns) {
  std::vector<io::CameraToWorld> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(at(i));
  const auto r = eval::run_coverage_sweep(poses, kChooser, {{"fixed"}, {3}, 1});
  EXPECT_FALSE(r.scored);
  TempDir dir;
  eval::write_sweep_csv(dir / "results.csv", r, "line5");
  EXPECT_EQ(read_text(dir / "results.csv").find("ate_r"), std::string::npos);
  EXPECT_EQ(eval::plot_sweep(dir.path(), r, "line5").size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir / "ate_vs_frames.png"));
}

}  // namespace
}  // namespace vge::test

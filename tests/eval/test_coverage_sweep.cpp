// Ground-truth coverage of camera subsets and the sweep built on it.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "eval/sweep.h"
#include "eval_test_util.h"
#include "io/dataset.h"

namespace vge::test {
namespace {

io::CameraToWorld cam(double x, double yaw_deg = 0) {
  io::CameraToWorld p;
  p.T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.T.translation() = Eigen::Vector3d(x, 0, 0);
  return p;
}

TEST(EvalCoverage, HandComputedRadii) {
  const std::vector<io::CameraToWorld> line = {cam(0), cam(1), cam(2)};  // diameter 2
  auto c = eval::subset_coverage(line, {0});
  EXPECT_NEAR(c.position_radius, 2.0, 1e-15);
  EXPECT_NEAR(c.position_radius_rel, 1.0, 1e-15);
  EXPECT_NEAR(c.pose_radius, 1.0, 1e-12);
  EXPECT_NEAR(c.pose_mean, (0 + 0.5 + 1.0) / 3, 1e-12);
  c = eval::subset_coverage(line, {1});
  EXPECT_NEAR(c.pose_radius, 0.5, 1e-12);
  EXPECT_EQ(eval::subset_coverage(line, {0, 1, 2}).pose_radius, 0.0);

  // Same place, turned 90 deg: only the rotation term is left.
  const std::vector<io::CameraToWorld> turn = {cam(0), cam(0, 90), cam(1)};
  c = eval::subset_coverage(turn, {0, 2});
  EXPECT_NEAR(c.rotation_radius_deg, 90.0, 1e-9);
  EXPECT_NEAR(c.pose_radius, 0.5, 1e-9);
  EXPECT_EQ(c.position_radius, 0.0);
}

TEST(EvalCoverage, BadSelectionIsRejected) {
  const std::vector<io::CameraToWorld> two = {cam(0), cam(1)};
  expect_error_containing([&] { eval::subset_coverage(two, {}); }, "empty selection");
  expect_error_containing([&] { eval::subset_coverage(two, {2}); }, "outside 0..1");
}

// Test choosers: the first k frames (clumped) and k frames spread evenly.
std::vector<int> first_k(int, int k) {
  std::vector<int> v;
  for (int i = 0; i < k; ++i) v.push_back(i);
  return v;
}
std::vector<int> spread(int n, int k) {
  std::vector<int> v;
  for (int j = 0; j < k; ++j) v.push_back(k == 1 ? 0 : j * (n - 1) / (k - 1));
  return v;
}
const eval::SubsetChooser kChooser = [](const std::string& s, int n, int k, uint64_t seed) {
  if (s == "first") return first_k(n, k);
  if (s == "spread") return spread(n, k);
  if (s == "shifted") {  // seed-dependent, to give a non-zero std
    auto v = first_k(n, k);
    for (auto& i : v) i = (i + int(seed)) % n;
    return v;
  }
  return std::vector<int>{0, 0};  // "broken": duplicates
};

TEST(EvalSweep, CellsPerStrategyAndSizeAndSkippedSizes) {
  std::vector<io::CameraToWorld> poses;
  for (int i = 0; i < 12; ++i) poses.push_back(cam(i, 3 * i));
  const auto r = eval::run_coverage_sweep(poses, kChooser, {{"first", "spread", "shifted"}, {10, 3, 20, 12}, 4});
  EXPECT_EQ(r.pool, 12);
  ASSERT_EQ(r.skipped_sizes, std::vector<int>{20});
  ASSERT_EQ(r.cells.size(), 9u);  // 3 strategies x sizes 3, 10, 12
  EXPECT_EQ(r.cells[0].strategy, "first");
  EXPECT_EQ(r.cells[0].frames, 3);
  EXPECT_EQ(r.cells[0].runs, 4);
  EXPECT_EQ(r.cells[0].std.pose_radius, 0.0);      // deterministic
  EXPECT_GT(r.cells[6].std.pose_radius, 0.0);      // "shifted" differs per seed
  EXPECT_EQ(r.cells[2].mean.pose_radius, 0.0);     // all 12 frames chosen
  for (int i = 0; i < 2; ++i)                      // spreading covers better than clumping
    EXPECT_LT(r.cells[3 + i].mean.pose_radius, r.cells[i].mean.pose_radius);
}

TEST(EvalSweep, InvalidSelectionsAndConfigsAreRejected) {
  const std::vector<io::CameraToWorld> poses = {cam(0), cam(1), cam(2)};
  expect_error_containing([&] { eval::run_coverage_sweep(poses, kChooser, {{"broken"}, {2}, 1}); }, "expected k distinct");
  expect_error_containing([&] { eval::run_coverage_sweep(poses, kChooser, {{"first"}, {0}, 1}); }, "sizes must be >= 1");
  expect_error_containing([&] { eval::run_coverage_sweep(poses, kChooser, {{"first"}, {2}, 0}); }, "--seeds");
}

// On a real sequence, evenly spread frames cover the walk better than the first k.
TEST(EvalSweep, SpreadBeatsClumpedOnVamrGroundTruth) {
  const auto ds = io::read_slam_dataset(eval_data("vamr_checkerboard_s4"));
  const auto poses = ds.gt_at_frames().poses;
  ASSERT_EQ(poses.size(), 184u);
  const auto r = eval::run_coverage_sweep(poses, kChooser, {{"first", "spread"}, {5, 10, 20}, 1});
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(r.cells[3 + i].mean.pose_radius, r.cells[i].mean.pose_radius) << "size " << r.cells[i].frames;
    if (i) {  // more frames, closer
      EXPECT_LE(r.cells[3 + i].mean.pose_mean, r.cells[3 + i - 1].mean.pose_mean);
    }
  }
}

TEST(EvalSweep, CsvAndPlotsAreWritten) {
  TempDir dir;
  std::vector<io::CameraToWorld> poses;
  for (int i = 0; i < 8; ++i) poses.push_back(cam(i));
  const auto r = eval::run_coverage_sweep(poses, kChooser, {{"first", "spread"}, {2, 4}, 2});
  eval::write_sweep_csv(dir / "results.csv", r, "line8");
  const std::string csv = read_text(dir / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "dataset,strategy,frames,pool,runs,pose_radius_mean,pose_radius_std,pose_mean_mean,pose_mean_std,"
            "position_radius_mean,position_radius_std,position_radius_rel_mean,position_radius_rel_std,"
            "rotation_radius_deg_mean,rotation_radius_deg_std");
  EXPECT_NE(csv.find("\nline8,first,2,8,2,0.857143,0.000000,"), std::string::npos) << csv;  // radius 6/7
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  eval::plot_sweep(dir.path(), r, "line8");
  EXPECT_TRUE(std::filesystem::file_size(dir / "coverage_radius.png") > 1000);
  EXPECT_TRUE(std::filesystem::file_size(dir / "coverage_mean.png") > 1000);
  const std::string table = eval::format_sweep_table(r);
  EXPECT_NE(table.find("spread"), std::string::npos);
}

}  // namespace
}  // namespace vge::test

// Pose AUC / RRA / RTA as VGGT's evaluation computes them, on hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "eval/pose_auc.h"
#include "eval_test_util.h"
#include "io/trajectory.h"

namespace vge::test {
namespace {

io::WorldToCamera w2c(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  io::WorldToCamera e;
  e.T.linear() = R;
  e.T.translation() = t;
  return e;
}
Eigen::Matrix3d rz(double deg) { return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();

eval::PairErrors errors_with_max(std::vector<double> max_err) {
  eval::PairErrors e;
  for (double m : max_err) {
    e.rotation_deg.push_back(m);
    e.translation_deg.push_back(0.0);
  }
  return e;
}

TEST(EvalPoseAuc, HandComputedHistogram) {
  // Max errors 0.5, 2.5, 10, 40 over 4 pairs, 30 bins: the cumulative histogram is
  // 0.25 for bins 0-1, 0.5 for bins 2-9, 0.75 for bins 10-29 (40 is beyond 30):
  // (2 * 0.25 + 8 * 0.5 + 20 * 0.75) / 30 = 19.5 / 30.
  EXPECT_NEAR(eval::pose_auc(errors_with_max({0.5, 2.5, 10, 40}), 30), 19.5 / 30, 1e-15);
  // The same errors at AUC@5: bins 0-1 hold 0.25, bins 2-4 hold 0.5 -> (0.5 + 1.5) / 5.
  EXPECT_NEAR(eval::pose_auc(errors_with_max({0.5, 2.5, 10, 40}), 5), 2.0 / 5, 1e-15);
}

TEST(EvalPoseAuc, BinEdgesFollowNumpyHistogram) {
  EXPECT_NEAR(eval::pose_auc(errors_with_max({1.0}), 3), 2.0 / 3, 1e-15);  // 1.0 opens bin 1
  EXPECT_NEAR(eval::pose_auc(errors_with_max({3.0}), 3), 1.0 / 3, 1e-15);  // the last edge is closed
  EXPECT_EQ(eval::pose_auc(errors_with_max({3.0000001}), 3), 0.0);
  EXPECT_NEAR(eval::pose_auc(errors_with_max({0.0}), 30), 1.0, 1e-15);
}

TEST(EvalPoseAuc, MaxOfRotationAndTranslationErrorCounts) {
  eval::PairErrors e;
  e.rotation_deg = {0.2, 4.5};
  e.translation_deg = {2.2, 0.1};  // per pair max: 2.2, 4.5
  // AUC@5: bins 0,1 -> 0; bins 2,3 -> 0.5; bin 4 -> 1.0: (0 + 0 + 0.5 + 0.5 + 1) / 5.
  EXPECT_NEAR(eval::pose_auc(e, 5), 2.0 / 5, 1e-15);
}

TEST(EvalPoseAuc, RelativeRotationAndTranslationErrors) {
  // Frame 1 is 1 m to the side of frame 0; the estimate turns it by 20 deg about z
  // while keeping the relative translation direction.
  const std::vector<io::WorldToCamera> gt = {w2c(I, {0, 0, 0}), w2c(I, {1, 0, 0})};
  const std::vector<io::WorldToCamera> turned = {w2c(I, {0, 0, 0}), w2c(rz(20), rz(20) * Eigen::Vector3d(1, 0, 0))};
  auto e = eval::relative_pose_errors(gt, turned);
  ASSERT_EQ(e.rotation_deg.size(), 1u);
  EXPECT_NEAR(e.rotation_deg[0], 20.0, 1e-9);
  EXPECT_NEAR(e.translation_deg[0], 0.0, 1e-5);  // VGGT's 1e-15 clamp floors it at ~3.6e-6 deg

  // Translation (1,0,0) vs (1,1,0): 45 deg apart, no rotation error.
  e = eval::relative_pose_errors(gt, {w2c(I, {0, 0, 0}), w2c(I, {1, 1, 0})});
  EXPECT_NEAR(e.translation_deg[0], 45.0, 1e-9);
  EXPECT_NEAR(e.rotation_deg[0], 0.0, 1e-5);

  // VGGT compares directions up to sign: the reversed translation counts as exact.
  e = eval::relative_pose_errors(gt, {w2c(I, {0, 0, 0}), w2c(I, {-1, 0, 0})});
  EXPECT_NEAR(e.translation_deg[0], 0.0, 1e-5);

  // Scale is irrelevant.
  e = eval::relative_pose_errors(gt, {w2c(I, {0, 0, 0}), w2c(I, {7, 7, 0})});
  EXPECT_NEAR(e.translation_deg[0], 45.0, 1e-9);
}

TEST(EvalPoseAuc, AllPairsAreCounted) {
  const std::vector<io::WorldToCamera> gt = {w2c(I, {0, 0, 0}), w2c(I, {1, 0, 0}), w2c(I, {0, 1, 0}), w2c(I, {0, 0, 1})};
  const auto e = eval::relative_pose_errors(gt, gt);
  EXPECT_EQ(e.rotation_deg.size(), 6u);  // 4 choose 2
  const auto acc = eval::pose_accuracy(gt, gt);
  EXPECT_EQ(acc.pairs, 6u);
  EXPECT_NEAR(acc.auc30, 1.0, 1e-15);
  EXPECT_EQ(acc.rra5, 1.0);
  EXPECT_EQ(acc.rta5, 1.0);
}

TEST(EvalPoseAuc, FractionBelowIsStrict) {
  EXPECT_EQ(eval::fraction_below({1, 5, 5.0001, 10}, 5), 0.25);
}

// AUC is invariant to a similarity of the world: the exact Sim(3) copy of real
// ground truth scores 1, the noisy copies less.
TEST(EvalPoseAuc, PeerCheckCopies) {
  const auto gt = io::read_tum_trajectory(eval_data("peer_checks/strecha_castle_p30/groundtruth_at_frames.txt"));
  const auto exact = io::read_tum_trajectory(eval_data("peer_checks/strecha_castle_p30/est_sim3_exact.txt"));
  const auto noisy = io::read_tum_trajectory(eval_data("peer_checks/strecha_castle_p30/est_sim3_noise.txt"));
  const auto to_w2c = [](const io::Trajectory& t) {
    std::vector<io::WorldToCamera> out;
    for (const auto& p : t.poses) out.push_back(io::to_world_to_camera(p));
    return out;
  };
  const auto a = eval::pose_accuracy(to_w2c(gt), to_w2c(exact));
  EXPECT_EQ(a.pairs, 30u * 29 / 2);
  EXPECT_NEAR(a.auc30, 1.0, 1e-12);
  const auto n = eval::pose_accuracy(to_w2c(gt), to_w2c(noisy));
  EXPECT_LT(n.auc30, 1.0);
  EXPECT_GT(n.auc30, 0.5);  // 5 cm / 0.5 deg noise on a 20 m courtyard walk: mostly right
}

TEST(EvalPoseAuc, BadInputsAreRejected) {
  const std::vector<io::WorldToCamera> one(1), two(2);
  expect_error_containing([&] { eval::relative_pose_errors(one, one); }, "at least 2");
  expect_error_containing([&] { eval::relative_pose_errors(one, two); }, "1 vs 2");
  expect_error_containing([] { eval::pose_auc(errors_with_max({1}), 0); }, ">= 1 degree");
}

}  // namespace
}  // namespace vge::test

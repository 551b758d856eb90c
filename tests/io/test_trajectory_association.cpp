// Timestamp association (TUM greedy nearest within a window) and interpolation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "eval/eval_test_util.h"
#include "io/trajectory.h"
#include "io/trajectory_association.h"

namespace vge::test {
namespace {

std::vector<std::pair<size_t, size_t>> pairs(const std::vector<io::StampMatch>& m) {
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& x : m) out.emplace_back(x.a, x.b);
  return out;
}
using P = std::vector<std::pair<size_t, size_t>>;

TEST(EvalIoAssociation, NearestWithinTheWindow) {
  const std::vector<double> gt = {0.0, 0.01, 0.02, 0.03, 0.04};
  const std::vector<double> est = {0.011, 0.0385, 0.5};  // 0.5 has no partner
  EXPECT_EQ(pairs(io::associate_stamps(gt, est, 0.02)), (P{{1, 0}, {4, 1}}));
}

TEST(EvalIoAssociation, WindowEdgeIsInclusiveAsEvo) {
  // Binary-exact stamps: |0.5 - 0| == 0.5 exactly.
  EXPECT_EQ(pairs(io::associate_stamps({0.0}, {0.5}, 0.5)), (P{{0, 0}}));
  EXPECT_TRUE(io::associate_stamps({0.0}, {0.5}, 0.4999).empty());
}

TEST(EvalIoAssociation, EachStampIsUsedOnceClosestFirst) {
  // Both estimates are nearest to gt 1.0; 1.001 is closer and wins it, 0.998 takes
  // its next candidate 0.99 (still within the window).
  EXPECT_EQ(pairs(io::associate_stamps({0.99, 1.0}, {0.998, 1.001}, 0.02)), (P{{0, 0}, {1, 1}}));
  // Without a second candidate the loser stays unmatched (evo would reuse gt 1.0).
  EXPECT_EQ(pairs(io::associate_stamps({1.0}, {0.998, 1.001}, 0.02)), (P{{0, 1}}));
}

TEST(EvalIoAssociation, UnsortedInputsAndEmptyLists) {
  EXPECT_EQ(pairs(io::associate_stamps({3.0, 1.0, 2.0}, {2.001, 0.999, 3.002}, 0.01)), (P{{0, 2}, {1, 1}, {2, 0}}));
  EXPECT_TRUE(io::associate_stamps({}, {1.0}, 0.02).empty());
  EXPECT_TRUE(io::associate_stamps({1.0}, {}, 0.02).empty());
  expect_error_containing([] { io::associate_stamps({1.0}, {1.0}, -0.1); }, "must be >= 0");
}

io::CameraToWorld pose(double x, double yaw_deg) {
  return io::pose_from_tum({x, 0, 0}, Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())));
}

TEST(EvalIoAssociation, InterpolationIsLinearAndSlerp) {
  io::Trajectory t;
  t.push_back(0.0, pose(0, 0));
  t.push_back(0.01, pose(1, 40));
  t.push_back(0.5, pose(2, 0));  // after a gap
  const auto mid = io::interpolate_pose(t, 0.0025, 0.02);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->centre().x(), 0.25, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->rotation()).angle() * 180 / M_PI, 10.0, 1e-9);
  EXPECT_EQ(io::interpolate_pose(t, 0.01, 0.0)->centre().x(), 1.0);  // exact stamp: no neighbour needed
  EXPECT_FALSE(io::interpolate_pose(t, 0.2, 0.02).has_value());      // across the gap
  EXPECT_FALSE(io::interpolate_pose(t, -0.001, 0.02).has_value());   // never extrapolated
  EXPECT_FALSE(io::interpolate_pose(t, 0.6, 0.02).has_value());
}

// peer_checks' groundtruth_at_frames.txt is the 100 Hz TUM ground truth
// interpolated at the frame stamps: our interpolation reproduces it.
TEST(EvalIoAssociation, InterpolationReproducesPeerCheckGroundTruth) {
  const auto raw = io::read_tum_trajectory(eval_data("tum_fr3_office_sg17/groundtruth.txt"));
  const auto want = io::read_tum_trajectory(eval_data("peer_checks/tum_fr3_office_sg17/groundtruth_at_frames.txt"));
  const auto got = io::associate(raw, want, io::AssociationOptions{0.02, true});
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_LT((got.gt[i].centre() - want.poses[i].centre()).norm(), 2e-9) << i;
    // Rotations agree to 1e-7: the file rounds quaternions to 9 decimals and the tool
    // that wrote it normalises after its own slerp.
    EXPECT_LT((got.gt[i].rotation() - want.poses[i].rotation()).cwiseAbs().maxCoeff(), 1e-7) << i;
  }
}

TEST(EvalIoAssociation, AssociatePairsPosesByStamp) {
  io::Trajectory gt, est;
  for (int i = 0; i < 10; ++i) gt.push_back(i * 0.01, pose(i, 0));
  est.push_back(0.0305, pose(100, 0));
  est.push_back(0.0599, pose(200, 0));
  const auto a = io::associate(gt, est, {});
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.gt_index, (std::vector<size_t>{3, 6}));
  EXPECT_EQ(a.est_index, (std::vector<size_t>{0, 1}));
  EXPECT_EQ(a.gt[1].centre().x(), 6.0);
  EXPECT_EQ(a.stamps[0], 0.0305);
}

}  // namespace
}  // namespace vge::test

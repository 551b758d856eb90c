// RPE on hand-made trajectories whose relative-motion errors are known.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "eval/trajectory_metrics.h"
#include "eval_test_util.h"

namespace vge::test {
namespace {

io::CameraToWorld at(double x, double y, double z, double yaw_deg = 0) {
  io::CameraToWorld p;
  p.T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

TEST(EvalRpe, ExactCopyHasZeroError) {
  const std::vector<io::CameraToWorld> gt = {at(0, 0, 0), at(1, 0, 0, 10), at(2, 1, 0, 20), at(3, 1, 1, 35)};
  const auto r = eval::compute_rpe(gt, gt, 1);
  EXPECT_EQ(r.translation.count, 3u);
  EXPECT_LT(r.translation.max, 1e-12);
  EXPECT_LT(r.rotation_deg.max, 1e-6);
}

TEST(EvalRpe, OneDisplacedFrameCostsTwoRelativeMotions) {
  const std::vector<io::CameraToWorld> gt = {at(0, 0, 0), at(1, 0, 0), at(2, 0, 0), at(3, 0, 0)};
  auto est = gt;
  est[2] = at(2, 0.1, 0);  // motions 1->2 and 2->3 are each off by 0.1
  const auto r = eval::compute_rpe(gt, est, 1);
  EXPECT_NEAR(r.translation.max, 0.1, 1e-12);
  EXPECT_NEAR(r.translation.min, 0.0, 1e-12);
  EXPECT_NEAR(r.translation.rmse, std::sqrt(2 * 0.01 / 3), 1e-12);
  EXPECT_LT(r.rotation_deg.max, 1e-9);
}

TEST(EvalRpe, RotationErrorIsTheRelativeAngle) {
  const std::vector<io::CameraToWorld> gt = {at(0, 0, 0), at(0, 0, 0), at(0, 0, 0)};
  const std::vector<io::CameraToWorld> est = {at(0, 0, 0), at(0, 0, 0, 10), at(0, 0, 0, 10)};
  const auto r1 = eval::compute_rpe(gt, est, 1);
  EXPECT_NEAR(r1.rotation_deg.max, 10.0, 1e-9);  // 0->1 turned 10 deg, 1->2 none
  EXPECT_NEAR(r1.rotation_deg.min, 0.0, 1e-9);
  const auto r2 = eval::compute_rpe(gt, est, 2);  // only the pair 0->2
  EXPECT_EQ(r2.rotation_deg.count, 1u);
  EXPECT_NEAR(r2.rotation_deg.mean, 10.0, 1e-9);
}

TEST(EvalRpe, RotationAngleIsAccurateNearZeroAndHalfTurn) {
  EXPECT_NEAR(eval::rotation_angle_deg(Eigen::AngleAxisd(1e-7, Eigen::Vector3d::UnitX()).toRotationMatrix()),
              1e-7 * 180 / M_PI, 1e-15);
  EXPECT_NEAR(eval::rotation_angle_deg(Eigen::AngleAxisd(M_PI - 1e-6, Eigen::Vector3d::UnitY()).toRotationMatrix()),
              180 - 1e-6 * 180 / M_PI, 1e-6);
}

TEST(EvalRpe, BadDeltaIsRejected) {
  const std::vector<io::CameraToWorld> gt(3);
  expect_error_containing([&] { eval::compute_rpe(gt, gt, 0); }, "delta must be >= 1");
}

}  // namespace
}  // namespace vge::test

// The pose conventions of io/pose_conventions.h, checked on known rotations and
// against independent data: the VAMR course's own poses (X_cam = R(w) X_board + t)
// must give the camera-to-world ground truth shipped beside them.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "eval/eval_test_util.h"
#include "io/pose_conventions.h"
#include "io/trajectory.h"

namespace vge::test {
namespace {

TEST(EvalIoPoseConventions, QuaternionOrders) {
  const double s = std::sqrt(0.5);
  // 90 deg about z: x -> y. TUM order (x y z w), COLMAP order (w x y z).
  const auto tum = io::quat_from_xyzw(0, 0, s, s), colmap = io::quat_from_wxyz(s, 0, 0, s);
  EXPECT_LT((tum * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((colmap.toRotationMatrix() - tum.toRotationMatrix()).norm(), 1e-15);
  const auto xyzw = io::quat_to_xyzw(tum), wxyz = io::quat_to_wxyz(tum);
  EXPECT_NEAR(xyzw[2], s, 1e-15);
  EXPECT_NEAR(xyzw[3], s, 1e-15);
  EXPECT_NEAR(wxyz[0], s, 1e-15);
  EXPECT_NEAR(wxyz[3], s, 1e-15);
  // -q is the same rotation; writers emit qw >= 0.
  EXPECT_NEAR(io::quat_to_xyzw(Eigen::Quaterniond(-s, 0, 0, -s))[3], s, 1e-15);
  // Readers normalise.
  EXPECT_NEAR(io::quat_from_xyzw(0, 0, 2, 2).norm(), 1.0, 1e-15);
}

TEST(EvalIoPoseConventions, DirectionsInvertEachOther) {
  io::CameraToWorld c2w = io::pose_from_tum({1, 2, 3}, io::quat_from_xyzw(0.1, -0.2, 0.3, 0.9));
  const auto w2c = io::to_world_to_camera(c2w);
  EXPECT_LT((w2c.centre() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-14);  // same camera centre either way
  EXPECT_LT((w2c.T * c2w.centre()).norm(), 1e-14);                     // the centre maps to the camera origin
  EXPECT_LT((io::to_camera_to_world(w2c).T.matrix() - c2w.T.matrix()).norm(), 1e-14);
  Eigen::Matrix<double, 3, 4> Rt;
  Rt << w2c.T.linear(), w2c.T.translation();
  EXPECT_LT((io::extrinsics_from_3x4(Rt).T.matrix() - w2c.T.matrix()).norm(), 0.0 + 1e-15);
}

TEST(EvalIoPoseConventions, VamrBoardPosesGiveTheShippedGroundTruth) {
  std::ifstream in(eval_data("vamr_checkerboard_s4/vamr_poses.txt"));
  ASSERT_TRUE(in);
  std::vector<io::CameraToWorld> from_course;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    Eigen::Vector3d w, t;
    ss >> w.x() >> w.y() >> w.z() >> t.x() >> t.y() >> t.z();
    io::WorldToCamera e;  // X_cam = R(w) X_board + t: world-to-camera
    e.T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    e.T.translation() = t;
    from_course.push_back(io::to_camera_to_world(e));
  }
  ASSERT_EQ(from_course.size(), 736u);
  const auto gt = io::read_tum_trajectory(eval_data("vamr_checkerboard_s4/groundtruth.txt"));
  ASSERT_EQ(gt.size(), 184u);
  for (size_t i = 0; i < gt.size(); ++i) {
    const size_t frame = size_t(gt.stamps[i]) - 1;  // stamp = frame number, 1-based; every 4th kept
    ASSERT_EQ(frame, 4 * i);
    EXPECT_LT((gt.poses[i].centre() - from_course[frame].centre()).norm(), 1e-8) << "frame " << frame + 1;
    EXPECT_LT((gt.poses[i].rotation() - from_course[frame].rotation()).cwiseAbs().maxCoeff(), 1e-8);
  }
}

}  // namespace
}  // namespace vge::test

// Umeyama alignment recovers a known similarity exactly and refuses degenerate input.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "eval/umeyama.h"
#include "eval_test_util.h"

namespace vge::test {
namespace {

struct KnownSim3 {
  double scale;
  Eigen::Vector3d rodrigues, t;
  int points;
  const char* name;
};
void PrintTo(const KnownSim3& c, std::ostream* os) { *os << c.name; }

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& w) {
  return w.norm() == 0 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
}

std::vector<Eigen::Vector3d> random_points(int n, uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(gen), u(gen), u(gen));
  return p;
}

class EvalUmeyamaKnown : public ::testing::TestWithParam<KnownSim3> {};

TEST_P(EvalUmeyamaKnown, RecoversTheTransformExactly) {
  const auto& c = GetParam();
  const Eigen::Matrix3d R = rodrigues(c.rodrigues);
  const auto from = random_points(c.points, 1234u + uint32_t(c.points));
  std::vector<Eigen::Vector3d> to;
  for (const auto& p : from) to.push_back(c.scale * R * p + c.t);

  const auto sim3 = eval::umeyama_alignment(from, to, eval::AlignMode::sim3);
  EXPECT_NEAR(sim3.scale, c.scale, 1e-12);
  EXPECT_LT((sim3.R - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((sim3.t - c.t).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_NEAR(sim3.R.determinant(), 1.0, 1e-12);
  for (size_t i = 0; i < from.size(); ++i) EXPECT_LT((sim3(from[i]) - to[i]).norm(), 1e-11);

  if (c.scale == 1.0) {  // a rigid motion is recovered by SE(3) as well
    const auto se3 = eval::umeyama_alignment(from, to, eval::AlignMode::se3);
    EXPECT_EQ(se3.scale, 1.0);
    EXPECT_LT((se3.R - R).cwiseAbs().maxCoeff(), 1e-12);
  } else {  // SE(3) must not absorb scale
    EXPECT_EQ(eval::umeyama_alignment(from, to, eval::AlignMode::se3).scale, 1.0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Transforms, EvalUmeyamaKnown,
    ::testing::Values(KnownSim3{0.5, {0.3, -1.1, 0.7}, {2, -1, 0.5}, 3, "peer_check_transform_3pts"},
                      KnownSim3{0.5, {0.3, -1.1, 0.7}, {2, -1, 0.5}, 50, "peer_check_transform_50pts"},
                      KnownSim3{1.0, {0, 0, 3.0}, {-4, 0, 10}, 17, "rigid_near_180deg"},
                      KnownSim3{123.0, {1e-3, 0, 0}, {0, 0, 0}, 9, "large_scale_tiny_rotation"},
                      KnownSim3{1e-3, {0, 0, 0}, {1, 1, 1}, 5, "tiny_scale_identity_rotation"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(EvalUmeyama, NoneIsIdentity) {
  const auto p = random_points(4, 1);
  const auto s = eval::umeyama_alignment(p, random_points(4, 2), eval::AlignMode::none);
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_TRUE(s.R.isIdentity());
  EXPECT_TRUE(s.t.isZero());
}

TEST(EvalUmeyama, MirroredPointsStillGiveARotation) {
  auto from = random_points(10, 3), to = from;
  for (auto& p : to) p.x() = -p.x();  // a reflection: the best proper rotation is not it
  const auto s = eval::umeyama_alignment(from, to, eval::AlignMode::se3);
  EXPECT_NEAR(s.R.determinant(), 1.0, 1e-12);
}

TEST(EvalUmeyama, DegenerateInputsAreRejected) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  expect_error_containing([&] { eval::umeyama_alignment(two, two, eval::AlignMode::sim3); }, "at least 3");
  expect_error_containing([&] { eval::umeyama_alignment(line, line, eval::AlignMode::se3); }, "collinear");
  expect_error_containing([&] { eval::umeyama_alignment(same, same, eval::AlignMode::sim3); }, "collinear");
  expect_error_containing([&] { eval::umeyama_alignment(line, two, eval::AlignMode::sim3); }, "4 vs 2");
  expect_error_containing([] { eval::parse_align_mode("sim2"); }, "none, se3 or sim3");
}

TEST(EvalUmeyama, Sim3MovesPosesWithTheWorld) {
  eval::Sim3 s{2.0, rodrigues({0, 0, 1.0}), {1, 2, 3}};
  io::CameraToWorld pose;
  pose.T.linear() = rodrigues({0.2, 0, 0});
  pose.T.translation() = Eigen::Vector3d(1, 0, 0);
  const auto moved = s(pose);
  EXPECT_LT((moved.centre() - s(Eigen::Vector3d(1, 0, 0))).norm(), 1e-15);
  EXPECT_LT((moved.rotation() - s.R * pose.rotation()).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace vge::test

// Accuracy / completeness / Chamfer: hand cases, a brute-force check of the k-d
// tree, and the Sim(3) path.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "eval/pointcloud_metrics.h"
#include "eval_test_util.h"

namespace vge::test {
namespace {

std::vector<Eigen::Vector3d> random_cloud(int n, uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(gen), u(gen), u(gen));
  return p;
}

TEST(EvalPointCloud, HandComputedDistances) {
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {1, 0, 0}};
  const std::vector<Eigen::Vector3d> pred = {{0, 0, 0.1}};
  const auto r = eval::compare_point_clouds(pred, gt, 0.5);
  EXPECT_NEAR(r.accuracy_mean, 0.1, 1e-15);  // pred -> nearest gt
  const double far = std::sqrt(1.01);        // (1,0,0) -> (0,0,0.1)
  EXPECT_NEAR(r.completeness_mean, (0.1 + far) / 2, 1e-15);
  EXPECT_NEAR(r.completeness_median, (0.1 + far) / 2, 1e-15);
  EXPECT_NEAR(r.chamfer, (0.1 + (0.1 + far) / 2) / 2, 1e-15);
  EXPECT_EQ(*r.precision, 1.0);
  EXPECT_EQ(*r.recall, 0.5);
  EXPECT_NEAR(*r.fscore, 2 * 1.0 * 0.5 / 1.5, 1e-15);
}

TEST(EvalPointCloud, KdTreeMatchesBruteForce) {
  const auto cloud = random_cloud(3000, 11), queries = random_cloud(500, 12);
  const auto got = eval::nearest_distances(cloud, queries);
  for (size_t i = 0; i < queries.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : cloud) best = std::min(best, (p - queries[i]).norm());
    ASSERT_NEAR(got[i], best, 1e-12) << "query " << i;
  }
}

TEST(EvalPointCloud, Sim3AlignedCopyIsZero) {
  const auto gt = random_cloud(400, 21);
  const eval::Sim3 truth{0.25, Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                         {5, -2, 1}};
  // The prediction lives in its own gauge: pred = truth^-1(gt).
  std::vector<Eigen::Vector3d> pred;
  for (const auto& p : gt) pred.push_back(truth.R.transpose() * (p - truth.t) / truth.scale);
  const auto align = eval::umeyama_alignment(pred, gt, eval::AlignMode::sim3);
  const auto r = eval::compare_point_clouds(pred, align, gt);
  EXPECT_LT(r.accuracy_mean, 1e-12);
  EXPECT_LT(r.completeness_mean, 1e-12);
  // Unaligned, the same clouds are far apart.
  EXPECT_GT(eval::compare_point_clouds(pred, gt).chamfer, 1.0);
}

TEST(EvalPointCloud, EmptyCloudIsRejected) {
  expect_error_containing([] { eval::compare_point_clouds({}, random_cloud(3, 1)); }, "non-empty");
}

}  // namespace
}  // namespace vge::test

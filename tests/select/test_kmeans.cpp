// k-means: the objective never increases, representatives are the real frames nearest
// the means, always k distinct frames (duplicates too), reproducible by seed.
#include <gtest/gtest.h>

#include "select/kmeans.h"
#include "select_test_util.h"
#include "support/gpu_fixture.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

double to_mean(const select::Embeddings& e, int64_t i, const std::vector<double>& means, int64_t c) {
  double s = 0;
  for (int64_t j = 0; j < e.dim; ++j) {
    const double d = e.data[size_t(i * e.dim + j)] - means[size_t(c * e.dim + j)];
    s += d * d;
  }
  return s;
}

// Gaussian blobs around `clusters` random centres.
select::Embeddings blobs(int64_t n, int64_t dim, int clusters, float spread, uint32_t seed) {
  select::Embeddings centres = random_embeddings(clusters, dim, seed), e = random_embeddings(n, dim, seed + 1);
  std::mt19937 rng(seed + 2);
  std::normal_distribution<float> g(0.f, spread);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < dim; ++j) e.data[size_t(i * dim + j)] = centres.data[size_t((i % clusters) * dim + j)] * 4 + g(rng);
  return e;
}

TEST(SelectKMeans, ObjectiveNeverIncreases) {
  const uint32_t seed = test_seed();
  for (int trial = 0; trial < 6; ++trial) {
    const auto e = trial % 2 ? random_embeddings(300, 16, seed + trial) : blobs(300, 8, 7, 1.0f, seed + trial);
    const auto r = select::select_kmeans(e, {12, uint64_t(trial), 200});
    ASSERT_GE(r.inertia_history.size(), 2u);
    for (size_t t = 1; t < r.inertia_history.size(); ++t)
      EXPECT_LE(r.inertia_history[t], r.inertia_history[t - 1] * (1 + 1e-12)) << "trial " << trial << " iteration " << t;
    EXPECT_TRUE(r.converged) << "trial " << trial;
    // The reported inertia is the objective of the final assignment and means.
    double inertia = 0;
    for (int64_t i = 0; i < e.n; ++i) inertia += to_mean(e, i, r.means, r.assignment[size_t(i)]);
    EXPECT_NEAR(r.inertia, inertia, 1e-9 * inertia);
    // At convergence each frame is assigned to its nearest mean.
    for (int64_t i = 0; i < e.n; ++i)
      for (int64_t c = 0; c < 12; ++c)
        ASSERT_LE(to_mean(e, i, r.means, r.assignment[size_t(i)]), to_mean(e, i, r.means, c) + 1e-9);
  }
}

// Tight blobs around the axis points 10·e_c, frame i in blob i % clusters: so far apart
// that k-means++ seeds one per blob (a wrong pick has odds ~1e-3) and Lloyd keeps it.
select::Embeddings axis_blobs(int64_t n, int64_t dim, int clusters, uint32_t seed) {
  select::Embeddings e = random_embeddings(n, dim, seed);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = 0; j < dim; ++j) e.data[size_t(i * dim + j)] *= 0.3f;
    e.data[size_t(i * dim + i % clusters)] += 10.f;
  }
  return e;
}

TEST(SelectKMeans, RepresentativesAreTheNearestRealFrames) {
  const auto e = axis_blobs(200, 6, 5, test_seed());
  const auto r = select::select_kmeans(e, {5, 3, 100});
  ASSERT_EQ(r.representative.size(), 5u);
  EXPECT_TRUE(distinct_ascending(r.indices, e.n));
  for (int64_t c = 0; c < 5; ++c) {
    int64_t nearest = 0;
    for (int64_t i = 1; i < e.n; ++i)
      if (to_mean(e, i, r.means, c) < to_mean(e, nearest, r.means, c)) nearest = i;
    EXPECT_EQ(r.representative[size_t(c)], nearest) << "cluster " << c;
  }
  // Well-separated blobs: one representative per blob (frame i belongs to blob i % 5).
  std::set<int64_t> blobs_hit;
  for (int64_t i : r.indices) blobs_hit.insert(i % 5);
  EXPECT_EQ(blobs_hit.size(), 5u);
}

TEST(SelectKMeans, DuplicatesStillGiveKDistinctFrames) {
  // 40 frames but only 3 distinct embeddings; ask for 6.
  select::Embeddings e = random_embeddings(3, 5, test_seed());
  select::Embeddings d;
  d.n = 40;
  d.dim = 5;
  for (int64_t i = 0; i < 40; ++i) d.data.insert(d.data.end(), e.data.begin() + (i % 3) * 5, e.data.begin() + (i % 3 + 1) * 5);
  const auto r = select::select_kmeans(d, {6, 9, 50});
  EXPECT_EQ(r.indices.size(), 6u);
  EXPECT_TRUE(distinct_ascending(r.indices, d.n));
  EXPECT_NEAR(r.inertia, 0.0, 1e-9);
  // All identical: still k distinct frames.
  select::Embeddings same;
  same.n = 10;
  same.dim = 3;
  same.data.assign(30, 0.5f);
  const auto s = select::select_kmeans(same, {4, 0, 10});
  EXPECT_TRUE(distinct_ascending(s.indices, 10));
  EXPECT_EQ(s.indices.size(), 4u);
}

TEST(SelectKMeans, ReproducibleBySeedAndKEqualsN) {
  const auto e = random_embeddings(50, 4, test_seed());
  EXPECT_EQ(select::select_kmeans(e, {7, 5, 100}).indices, select::select_kmeans(e, {7, 5, 100}).indices);
  const auto all = select::select_kmeans(e, {50, 1, 100});
  EXPECT_EQ(all.indices.size(), 50u);
  EXPECT_NEAR(all.inertia, 0.0, 1e-9);
}

TEST(SelectKMeans, RejectsBadK) {
  const auto e = random_embeddings(5, 2, 1);
  EXPECT_THROW(select::select_kmeans(e, {0, 0, 10}), Error);
  EXPECT_THROW(select::select_kmeans(e, {6, 0, 10}), Error);
}

}  // namespace
}  // namespace vge::test

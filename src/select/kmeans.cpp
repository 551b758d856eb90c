#include "select/kmeans.h"

#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "select/rng.h"
#include "vggt_edge/error.h"

namespace vge::select {

namespace {

using MatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Squared distances [n, k] of every frame to every mean, in double:
// ||x||² - 2 x·m + ||m||² through one GEMM (clamped at 0 against rounding).
MatD distances(const MatD& x, const Eigen::VectorXd& x_norm2, const MatD& means) {
  MatD d = -2.0 * (x * means.transpose());
  const Eigen::VectorXd m_norm2 = means.rowwise().squaredNorm();
  d.colwise() += x_norm2;
  d.rowwise() += m_norm2.transpose();
  return d.cwiseMax(0.0);
}

// k-means++ (Arthur & Vassilvitskii): the first seed uniformly, each next one with
// probability proportional to its squared distance to the nearest seed so far. When
// every remaining distance is 0 (fewer distinct frames than k), a not-yet-chosen frame
// is taken uniformly so the seeds stay distinct frames.
std::vector<int64_t> kmeanspp_seeds(const MatD& x, int64_t k, Rng& rng) {
  const int64_t n = x.rows();
  std::vector<int64_t> seeds{int64_t(rng.below(uint64_t(n)))};
  std::vector<bool> taken(size_t(n), false);
  taken[size_t(seeds[0])] = true;
  Eigen::VectorXd d2 = (x.rowwise() - x.row(seeds[0])).rowwise().squaredNorm();
  while (int64_t(seeds.size()) < k) {
    for (int64_t i = 0; i < n; ++i)
      if (taken[size_t(i)]) d2[i] = 0;
    const double total = d2.sum();
    int64_t pick = -1;
    if (total > 0) {
      const double u = rng.unit() * total;
      double acc = 0;
      for (int64_t i = 0; i < n && pick < 0; ++i) {
        acc += d2[i];
        if (d2[i] > 0 && u < acc) pick = i;
      }
      if (pick < 0)  // u landed in the rounding slack at the very end
        for (int64_t i = n - 1; i >= 0 && pick < 0; --i)
          if (d2[i] > 0) pick = i;
    } else {
      int64_t r = int64_t(rng.below(uint64_t(n - int64_t(seeds.size()))));
      for (int64_t i = 0; i < n && pick < 0; ++i)
        if (!taken[size_t(i)] && r-- == 0) pick = i;
    }
    seeds.push_back(pick);
    taken[size_t(pick)] = true;
    d2 = d2.cwiseMin((x.rowwise() - x.row(pick)).rowwise().squaredNorm());
  }
  return seeds;
}

// Assigns each frame to its nearest mean (ties: the lowest cluster); returns the inertia.
double assign(const MatD& d, std::vector<int64_t>& assignment) {
  double inertia = 0;
  for (int64_t i = 0; i < d.rows(); ++i) {
    Eigen::Index c;
    inertia += d.row(i).minCoeff(&c);
    assignment[size_t(i)] = c;
  }
  return inertia;
}

// Means of the clusters. An empty cluster takes the frame farthest from its own mean
// (out of a cluster with more than one frame): that lowers the objective, so the
// inertia still never increases, and all k clusters stay non-empty whenever there are
// k distinct frames.
void update_means(const MatD& x, const MatD& d, std::vector<int64_t>& assignment, MatD& means) {
  const int64_t n = x.rows(), k = means.rows();
  std::vector<int64_t> count(size_t(k), 0);
  for (int64_t i = 0; i < n; ++i) ++count[size_t(assignment[size_t(i)])];
  for (int64_t c = 0; c < k; ++c) {
    if (count[size_t(c)] > 0) continue;
    int64_t far = -1;
    double far_d = 0;
    for (int64_t i = 0; i < n; ++i) {
      const int64_t a = assignment[size_t(i)];
      if (count[size_t(a)] > 1 && d(i, a) > far_d) far = i, far_d = d(i, a);
    }
    if (far < 0) break;  // every frame coincides with its mean: nothing to gain
    --count[size_t(assignment[size_t(far)])];
    assignment[size_t(far)] = c;
    count[size_t(c)] = 1;
  }
  MatD sum = MatD::Zero(k, x.cols());
  for (int64_t i = 0; i < n; ++i) sum.row(assignment[size_t(i)]) += x.row(i);
  for (int64_t c = 0; c < k; ++c)
    if (count[size_t(c)] > 0) means.row(c) = sum.row(c) / double(count[size_t(c)]);
}

// Representative of each cluster = the real frame nearest its mean. Pairs (cluster, frame)
// are taken in increasing distance, so each cluster gets its nearest frame unless a closer
// cluster already has it, then its nearest free one: k distinct frames.
std::vector<int64_t> representatives(const MatD& d) {
  const int64_t n = d.rows(), k = d.cols();
  std::vector<std::pair<double, std::pair<int64_t, int64_t>>> pairs;  // (dist, (cluster, frame))
  pairs.reserve(size_t(n * k));
  for (int64_t i = 0; i < n; ++i)
    for (int64_t c = 0; c < k; ++c) pairs.push_back({d(i, c), {c, i}});
  std::sort(pairs.begin(), pairs.end());
  std::vector<int64_t> rep(size_t(k), -1);
  std::vector<bool> used(size_t(n), false);
  int64_t done = 0;
  for (const auto& [dist, cf] : pairs) {
    const auto [c, i] = cf;
    if (rep[size_t(c)] >= 0 || used[size_t(i)]) continue;
    rep[size_t(c)] = i;
    used[size_t(i)] = true;
    if (++done == k) break;
  }
  return rep;
}

}  // namespace

KMeansResult select_kmeans(const Embeddings& e, const KMeansOptions& o) {
  if (o.k < 1 || o.k > e.n)
    throw Error("kmeans: k = " + std::to_string(o.k) + " must be in [1, " + std::to_string(e.n) + "]");
  if (o.max_iters < 0) throw Error("kmeans: max_iters must be >= 0");
  const int64_t n = e.n, k = o.k;
  const MatD x = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                     e.data.data(), n, e.dim).cast<double>();
  const Eigen::VectorXd x_norm2 = x.rowwise().squaredNorm();
  Rng rng(o.seed);

  KMeansResult r;
  MatD means(k, e.dim);
  const auto seeds = kmeanspp_seeds(x, k, rng);
  for (int64_t c = 0; c < k; ++c) means.row(c) = x.row(seeds[size_t(c)]);
  r.assignment.assign(size_t(n), -1);
  MatD d = distances(x, x_norm2, means);
  r.inertia_history.push_back(assign(d, r.assignment));

  for (r.iterations = 0; r.iterations < o.max_iters; ++r.iterations) {
    update_means(x, d, r.assignment, means);
    d = distances(x, x_norm2, means);
    std::vector<int64_t> next(static_cast<size_t>(n));
    r.inertia_history.push_back(assign(d, next));
    const bool same = next == r.assignment;
    r.assignment = std::move(next);
    if (same) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  r.inertia = r.inertia_history.back();
  r.representative = representatives(d);
  r.indices = r.representative;
  std::sort(r.indices.begin(), r.indices.end());
  r.means.assign(means.data(), means.data() + means.size());
  return r;
}

}  // namespace vge::select

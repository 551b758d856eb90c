#include "select/kcenter.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ops/kcenter.h"
#include "runtime/context.h"
#include "select/rng.h"
#include "vggt_edge/error.h"

namespace vge::select {

FirstCentre parse_first_centre(const std::string& s) {
  if (s == "frame0") return FirstCentre::Frame0;
  if (s == "medoid") return FirstCentre::Medoid;
  if (s == "random") return FirstCentre::Random;
  throw UsageError("--first " + s + ": expected frame0, medoid or random");
}

const char* first_centre_name(FirstCentre f) {
  switch (f) {
    case FirstCentre::Frame0: return "frame0";
    case FirstCentre::Medoid: return "medoid";
    case FirstCentre::Random: return "random";
  }
  return "?";
}

namespace {

// argmin_i sum_j ||x_i - x_j|| through Gram-matrix blocks (bounded memory: 256 rows at a time).
int64_t medoid(const Embeddings& e) {
  using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const MatF> x(e.data.data(), e.n, e.dim);
  const Eigen::VectorXd norm2 = x.cast<double>().rowwise().squaredNorm();
  int64_t best = 0;
  double best_sum = std::numeric_limits<double>::infinity();
  constexpr int64_t kBlock = 256;
  for (int64_t r0 = 0; r0 < e.n; r0 += kBlock) {
    const int64_t rows = std::min(kBlock, e.n - r0);
    const MatF gram = x.middleRows(r0, rows) * x.transpose();
    for (int64_t i = 0; i < rows; ++i) {
      double s = 0;
      for (int64_t j = 0; j < e.n; ++j) s += std::sqrt(std::max(0.0, norm2[r0 + i] + norm2[j] - 2.0 * gram(i, j)));
      if (s < best_sum) best_sum = s, best = r0 + i;
    }
  }
  return best;
}

void require_k(const Embeddings& e, int64_t k) {
  if (k < 1 || k > e.n) throw Error("kcenter: k = " + std::to_string(k) + " must be in [1, " + std::to_string(e.n) + "]");
}

}  // namespace

int64_t first_centre_index(const Embeddings& e, FirstCentre f, uint64_t seed) {
  if (e.n < 1) throw Error("kcenter: no frames");
  switch (f) {
    case FirstCentre::Frame0: return 0;
    case FirstCentre::Medoid: return medoid(e);
    case FirstCentre::Random: return int64_t(Rng(seed).below(uint64_t(e.n)));
  }
  return 0;
}

KCenterResult farthest_first_cpu(const Embeddings& e, int64_t first, int64_t k) {
  require_k(e, k);
  if (first < 0 || first >= e.n) throw Error("kcenter: first centre " + std::to_string(first) + " is not a frame");
  KCenterResult r;
  r.backend = "cpu";
  // min_dist[i]: squared distance to the nearest centre so far; -1 marks centres.
  std::vector<double> min_dist(size_t(e.n), std::numeric_limits<double>::infinity());
  int64_t c = first;
  double worst = 0;
  for (int64_t t = 0;; ++t) {
    r.order.push_back(c);
    min_dist[size_t(c)] = -1;
    int64_t next = -1;
    worst = -1;
    for (int64_t i = 0; i < e.n; ++i) {
      if (min_dist[size_t(i)] < 0) continue;
      min_dist[size_t(i)] = std::min(min_dist[size_t(i)], squared_distance(e.row_ptr(i), e.row_ptr(c), e.dim));
      if (min_dist[size_t(i)] > worst) worst = min_dist[size_t(i)], next = i;
    }
    if (t + 1 == k) break;
    c = next;
  }
  r.radius = std::sqrt(std::max(worst, 0.0));
  r.indices = r.order;
  std::sort(r.indices.begin(), r.indices.end());
  return r;
}

KCenterResult select_kcenter(const Embeddings& e, const KCenterOptions& o, Context* ctx) {
  require_k(e, o.k);
  const int64_t first = first_centre_index(e, o.first, o.seed);
  if (!ctx || !ops::kcenter_fits(*ctx, e.n, e.dim)) return farthest_first_cpu(e, first, o.k);
  Tensor x = Tensor::from_host(*ctx, {e.n, e.dim}, e.data.data(), "embeddings");
  ops::KCenterBuffers buffers(*ctx, e.n, o.k);
  Recorder rec(*ctx);
  ops::record_farthest_first(rec, x, first, o.k, buffers.views());
  rec.run();
  const auto g = ops::read_farthest_first(*ctx, buffers.views(), o.k);
  KCenterResult r;
  r.order = g.order;
  r.radius = g.radius;
  r.gpu_ms = rec.gpu_span_us() >= 0 ? rec.gpu_span_us() * 1e-3 : -1;
  r.backend = "vulkan (" + ctx->caps().name + ")";
  r.indices = r.order;
  std::sort(r.indices.begin(), r.indices.end());
  return r;
}

}  // namespace vge::select

#pragma once
// k-means selection: k-means++ seeding, Lloyd iterations until the assignments stop
// changing (or max_iters), then the representative of each cluster is the real frame
// nearest its mean. Always k distinct frames, also with duplicate frames.
#include <cstdint>
#include <vector>

#include "select/embeddings.h"

namespace vge::select {

struct KMeansOptions {
  int64_t k = 0;
  uint64_t seed = 0;
  int max_iters = 100;
};

struct KMeansResult {
  std::vector<int64_t> indices;         // representatives, ascending
  std::vector<int64_t> representative;  // [k] representative of cluster c
  std::vector<int64_t> assignment;      // [n] cluster of each frame
  std::vector<double> means;            // [k, dim]
  double inertia = 0;                   // sum_i ||x_i - mean_{a(i)}||² at the end
  std::vector<double> inertia_history;  // after seeding, then after each Lloyd iteration
  int iterations = 0;                   // Lloyd iterations run
  bool converged = false;               // assignments stopped changing before max_iters
};

// Requires 1 <= k <= e.n.
KMeansResult select_kmeans(const Embeddings& e, const KMeansOptions& options);

}  // namespace vge::select

#pragma once
// Test helpers for selection: seeded embeddings and the definitions the strategies
// are checked against, written naively (recomputed from scratch, no shortcuts).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "select/embeddings.h"

namespace vge::test {

// n x dim floats uniform in [-1, 1).
inline select::Embeddings random_embeddings(int64_t n, int64_t dim, uint32_t seed) {
  select::Embeddings e;
  e.n = n;
  e.dim = dim;
  e.method = "test-random";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  e.data.resize(size_t(n * dim));
  for (auto& v : e.data) v = u(rng);
  return e;
}

// Small integers in [0, levels): squared distances are exact integers in float and
// double alike (whatever the summation order), and ties are frequent.
inline select::Embeddings integer_embeddings(int64_t n, int64_t dim, int levels, uint32_t seed) {
  select::Embeddings e = random_embeddings(n, dim, seed);
  std::mt19937 rng(seed);
  for (auto& v : e.data) v = float(rng() % uint32_t(levels));
  return e;
}

inline double dist(const select::Embeddings& e, int64_t a, int64_t b) {
  double s = 0;
  for (int64_t j = 0; j < e.dim; ++j) {
    const double d = double(e.data[size_t(a * e.dim + j)]) - e.data[size_t(b * e.dim + j)];
    s += d * d;
  }
  return std::sqrt(s);
}

// Distance of frame i to the nearest of `centres`.
inline double to_set(const select::Embeddings& e, int64_t i, const std::vector<int64_t>& centres) {
  double best = std::numeric_limits<double>::infinity();
  for (int64_t c : centres) best = std::min(best, dist(e, i, c));
  return best;
}

inline double radius_of(const select::Embeddings& e, const std::vector<int64_t>& centres) {
  double r = 0;
  for (int64_t i = 0; i < e.n; ++i) r = std::max(r, to_set(e, i, centres));
  return r;
}

// The definition: c_t = argmax over frames not chosen of min_{j<t} ||x_i - c_j||, lowest index on ties.
inline std::vector<int64_t> naive_farthest_first(const select::Embeddings& e, int64_t first, int64_t k) {
  std::vector<int64_t> order{first};
  while (int64_t(order.size()) < k) {
    int64_t best = -1;
    double best_d = -1;
    for (int64_t i = 0; i < e.n; ++i) {
      if (std::find(order.begin(), order.end(), i) != order.end()) continue;
      const double d = to_set(e, i, order);
      if (d > best_d) best_d = d, best = i;
    }
    order.push_back(best);
  }
  return order;
}

// Optimal k-center radius with centres among the frames, by enumerating every k-subset.
inline double brute_force_optimum(const select::Embeddings& e, int64_t k) {
  std::vector<bool> pick(size_t(e.n), false);
  std::fill(pick.begin(), pick.begin() + k, true);
  double best = std::numeric_limits<double>::infinity();
  do {
    std::vector<int64_t> c;
    for (int64_t i = 0; i < e.n; ++i)
      if (pick[size_t(i)]) c.push_back(i);
    best = std::min(best, radius_of(e, c));
  } while (std::prev_permutation(pick.begin(), pick.end()));
  return best;
}

inline bool distinct_ascending(const std::vector<int64_t>& v, int64_t n) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] < 0 || v[i] >= n) return false;
    if (i && v[i] <= v[i - 1]) return false;
  }
  return true;
}

}  // namespace vge::test

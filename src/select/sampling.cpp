#include "select/sampling.h"

#include <algorithm>
#include <set>

#include "select/rng.h"
#include "vggt_edge/error.h"

namespace vge::select {

namespace {
void require_k(int64_t n, int64_t k, const char* what) {
  if (k < 1 || k > n)
    throw Error(std::string(what) + ": k = " + std::to_string(k) + " must be in [1, " + std::to_string(n) + "]");
}
}  // namespace

std::vector<int64_t> select_uniform(int64_t n, int64_t k) {
  require_k(n, k, "uniform");
  std::vector<int64_t> out(static_cast<size_t>(k));
  if (k == 1) return {0};
  // __int128: j * (n-1) overflows int64 only for absurd n, but costs nothing to rule out.
  for (int64_t j = 0; j < k; ++j) out[size_t(j)] = int64_t((__int128)j * (n - 1) / (k - 1));
  return out;
}

std::vector<int64_t> select_random(int64_t n, int64_t k, uint64_t seed) {
  require_k(n, k, "random");
  Rng rng(seed);
  std::set<int64_t> chosen;
  for (int64_t j = n - k; j < n; ++j) {
    const auto t = int64_t(rng.below(uint64_t(j) + 1));
    chosen.insert(chosen.count(t) ? j : t);
  }
  return {chosen.begin(), chosen.end()};
}

}  // namespace vge::select

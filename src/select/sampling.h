#pragma once
// The two strategies that ignore content, exactly as the paper defines them.
// Both require 1 <= k <= n (select.h validates user input first) and return
// ascending, distinct frame indices.
#include <cstdint>
#include <vector>

namespace vge::select {

// u_j = floor(j (n-1) / (k-1)), j = 0..k-1; k = 1 gives frame 0. Distinct because the
// step (n-1)/(k-1) is at least 1 when k <= n.
std::vector<int64_t> select_uniform(int64_t n, int64_t k);

// k distinct indices drawn uniformly without replacement (Floyd's algorithm, O(k)).
std::vector<int64_t> select_random(int64_t n, int64_t k, uint64_t seed);

}  // namespace vge::select

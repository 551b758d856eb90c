#pragma once
// Metric k-center by farthest-first traversal (Gonzalez 1985), the paper's strategy:
//   c_0 = first;  c_t = argmax_i min_{j<t} ||x_i - c_j||  (ties: the lowest index)
// a 2-approximation of the optimal covering radius. Chosen frames never win again, so
// the k centres are distinct frames even when frames are duplicates. The distance
// pass runs on the GPU (ops/kcenter.h, all k steps in one submission) when a Context
// is given and the embeddings fit one binding; farthest_first_cpu is its reference.
#include <cstdint>
#include <string>
#include <vector>

#include "select/embeddings.h"

namespace vge {
class Context;
}

namespace vge::select {

enum class FirstCentre {
  Frame0,  // the paper's default
  Medoid,  // the frame with the least sum of distances to all others (O(n² D))
  Random,  // uniformly, by seed
};
FirstCentre parse_first_centre(const std::string& s);  // "frame0" | "medoid" | "random"
const char* first_centre_name(FirstCentre f);

struct KCenterOptions {
  int64_t k = 0;
  FirstCentre first = FirstCentre::Frame0;
  uint64_t seed = 0;
};

struct KCenterResult {
  std::vector<int64_t> indices;  // ascending
  std::vector<int64_t> order;    // in the order chosen (order[0] = the first centre)
  double radius = 0;             // covering radius max_i min_j ||x_i - c_j|| of the k centres
  std::string backend;           // "vulkan (<device>)" or "cpu"
  double gpu_ms = -1;            // GPU time of the traversal, when it ran there
};

int64_t first_centre_index(const Embeddings& e, FirstCentre f, uint64_t seed);

// Requires 1 <= k <= e.n and 0 <= first < e.n. Distances in double.
KCenterResult farthest_first_cpu(const Embeddings& e, int64_t first, int64_t k);

// ctx == nullptr, or embeddings too large for one GPU binding: the CPU traversal.
KCenterResult select_kcenter(const Embeddings& e, const KCenterOptions& options, Context* ctx);

}  // namespace vge::select

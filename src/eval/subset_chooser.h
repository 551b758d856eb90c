#pragma once
// What the sweep needs from frame selection: given a strategy name, a pool of n
// frames, a subset size k and a seed, the chosen frame indices (k distinct, in
// 0..n-1). The strategies themselves live in src/select (vge::select); the CLI
// (cli/cmd_sweep.cpp) adapts them to this signature, which keeps vge_eval free of
// the GPU-backed selection library and lets tests plug in hand-made choosers.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vge::eval {

using SubsetChooser = std::function<std::vector<int>(const std::string& strategy, int n, int k, uint64_t seed)>;

}  // namespace vge::eval

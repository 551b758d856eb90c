#pragma once
// Summary statistics of per-item errors, as evo reports them (std is the
// population standard deviation, numpy's default).
#include <cstddef>
#include <vector>

namespace vge::eval {

struct ErrorStats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};

// All zeros for an empty list.
ErrorStats summarize(const std::vector<double>& errors);

}  // namespace vge::eval

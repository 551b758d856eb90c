#include "select/embeddings.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vggt_edge/error.h"

namespace vge::select {

void validate(const Embeddings& e, const std::string& what) {
  if (e.n < 0 || e.dim < 0 || uint64_t(e.n) * uint64_t(e.dim) != e.data.size())
    throw Error(what + ": embeddings hold " + std::to_string(e.data.size()) + " values, expected [" +
                std::to_string(e.n) + ", " + std::to_string(e.dim) + "]");
  if (e.n > 0 && e.dim == 0) throw Error(what + ": embeddings have dimension 0");
  if (!e.names.empty() && int64_t(e.names.size()) != e.n)
    throw Error(what + ": " + std::to_string(e.names.size()) + " frame names for " + std::to_string(e.n) + " embeddings");
  for (size_t i = 0; i < e.data.size(); ++i)
    if (!std::isfinite(e.data[i]))
      throw Error(what + ": embedding of frame " + std::to_string(int64_t(i) / e.dim) + " is not finite (NaN or Inf)");
}

double squared_distance(const float* a, const float* b, int64_t dim) {
  double s = 0;
  for (int64_t j = 0; j < dim; ++j) {
    const double d = double(a[j]) - double(b[j]);
    s += d * d;
  }
  return s;
}

double covering_radius(const Embeddings& e, std::span<const int64_t> centres) {
  if (centres.empty() || e.n == 0) return e.n == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  double worst = 0;
  for (int64_t i = 0; i < e.n; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (int64_t c : centres) best = std::min(best, squared_distance(e.row_ptr(i), e.row_ptr(c), e.dim));
    worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

}  // namespace vge::select

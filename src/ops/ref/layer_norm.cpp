#include "ops/ref/reference.h"

#include "ops/ref/eigen_views.h"

#include <cmath>

namespace vge::ref {

void layer_norm(std::span<const float> x, std::span<const float> weight, std::span<const float> bias,
                int64_t rows, int64_t C, float eps, std::span<float> y) {
  if (C == 0) return;
  const Eigen::Map<const MatF> X(x.data(), rows, C);
  Eigen::Map<MatF> Y(y.data(), rows, C);
  for (int64_t r = 0; r < rows; ++r) {
    const RowD row = X.row(r).cast<double>().array();
    const double mean = row.mean();
    const RowD centered = row - mean;
    const double var = centered.square().mean();  // biased, as nn.LayerNorm
    RowD t = centered / std::sqrt(var + double(eps));
    if (!weight.empty())
      t = t * Eigen::Map<const RowF>(weight.data(), C).cast<double>().array() +
          Eigen::Map<const RowF>(bias.data(), C).cast<double>().array();
    Y.row(r) = t.matrix().cast<float>();
  }
}

}  // namespace vge::ref

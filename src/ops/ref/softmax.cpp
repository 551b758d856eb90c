#include "ops/ref/reference.h"

#include "ops/ref/eigen_views.h"

namespace vge::ref {

void softmax(std::span<const float> x, int64_t rows, int64_t C, float scale, std::span<float> y) {
  if (C == 0) return;
  const Eigen::Map<const MatF> X(x.data(), rows, C);
  Eigen::Map<MatF> Y(y.data(), rows, C);
  for (int64_t r = 0; r < rows; ++r) {
    const RowD z = X.row(r).cast<double>().array() * double(scale);
    const RowD e = (z - z.maxCoeff()).exp();  // max-subtracted: no overflow
    Y.row(r) = (e / e.sum()).matrix().cast<float>();
  }
}

}  // namespace vge::ref

#include "ops/ref/reference.h"

#include "ops/ref/eigen_views.h"

#include <algorithm>

namespace vge::ref {

void linear(std::span<const float> x, std::span<const float> w, std::span<const float> bias,
            int64_t M, int64_t N, int64_t K, std::span<float> y, bool gelu_after) {
  const Eigen::Map<const MatF> X(x.data(), M, K), W(w.data(), N, K);
  Eigen::Map<MatF> Y(y.data(), M, N);
  const MatD Wd = W.cast<double>();
  // Blocks of rows bound the double copy of X (the split-binding test has M ≈ 33k, K = 1024).
  constexpr int64_t kRows = 1024;
  for (int64_t m0 = 0; m0 < M; m0 += kRows) {
    const int64_t rows = std::min(kRows, M - m0);
    MatD acc = X.middleRows(m0, rows).cast<double>() * Wd.transpose();
    if (!bias.empty()) acc.rowwise() += Eigen::Map<const RowF>(bias.data(), N).cast<double>();
    if (gelu_after)
      Y.middleRows(m0, rows) = acc.unaryExpr([](double v) { return gelu(float(v)); });
    else
      Y.middleRows(m0, rows) = acc.cast<float>();
  }
}

}  // namespace vge::ref

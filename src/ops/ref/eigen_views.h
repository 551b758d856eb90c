#pragma once
// Row-major Eigen views of the flat spans (PyTorch's layout) for the references computed as
// Eigen expressions in double (gemm, layer_norm, softmax).
#include <Eigen/Dense>

namespace vge::ref {

using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowF = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using RowD = Eigen::Array<double, 1, Eigen::Dynamic>;

}  // namespace vge::ref

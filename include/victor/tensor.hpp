// The numeric types every part of victor exchanges: row-major fp32 Eigen matrices, like PyTorch's
// `tokens x features` activations, and row vectors for single embeddings.
#pragma once

#include <Eigen/Core>

namespace victor {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowVector = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using Vector = Eigen::VectorXf;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;
using ConstRowRef = Eigen::Ref<const RowVector>;

}  // namespace victor

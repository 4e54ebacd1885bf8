// Eigen aliases shared by every layer.
#pragma once

#include <Eigen/Core>

namespace tdes {

// row-major so that row i (env i, sample i) is contiguous
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXd;

}  // namespace tdes

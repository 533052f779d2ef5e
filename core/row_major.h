#pragma once

#include <Eigen/Dense>
#include <vector>

namespace guidedrl {

// Matrices as the interfaces hold them (LinearModel, PriorContext: row-major vectors) and as
// configs write them (lists of rows).
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline Eigen::MatrixXd from_rows(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd M(rows.size(), rows.empty() ? 0 : rows.front().size());
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) M(i, j) = rows[i][j];
  }
  return M;
}

inline Eigen::MatrixXd from_row_major(const std::vector<double>& values, Eigen::Index rows,
                                      Eigen::Index cols) {
  return Eigen::Map<const RowMajorMatrix>(values.data(), rows, cols);
}

inline std::vector<double> to_row_major(const Eigen::MatrixXd& M) {
  std::vector<double> values(M.size());
  Eigen::Map<RowMajorMatrix>(values.data(), M.rows(), M.cols()) = M;
  return values;
}

}  // namespace guidedrl

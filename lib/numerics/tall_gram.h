#pragma once
// The Gram matrix A' A of a tall, narrow matrix (m rows >> n columns), as column-pair dot
// products over blocks of rows.
//
// Least squares forms J' J of Jacobians with tens of thousands of rows and a handful of columns.
// Eigen's rankUpdate routes that through its GEMM kernels, which pack A into panels first; at
// 30 000 x 5 the packing costs more than the 450 000 multiply-adds themselves (0.12 ms against
// 0.03 ms per product, doc/performance.md). Dot products of contiguous column segments vectorize
// as they are, and a block of rows stays in cache while its n (n + 1) / 2 products run.
#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <span>
#include <vector>

namespace emadiag {

/// Adds the Gram matrix of the listed columns of A to H at those columns:
/// H(c_a, c_b) += A.col(c_a) . A.col(c_b), both triangles. A is column-major, any outer stride.
inline void add_tall_gram(const Eigen::Ref<const Eigen::MatrixXd>& A, std::span<const int> columns,
                          Eigen::MatrixXd& H) {
  constexpr Eigen::Index kBlockRows = 2048;  // 8 columns of it: 128 KB, in L2
  const Eigen::Index m = A.rows();
  for (Eigen::Index r0 = 0; r0 < m; r0 += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, m - r0);
    for (std::size_t a = 0; a < columns.size(); ++a)
      for (std::size_t b = 0; b <= a; ++b) {
        const int ca = columns[a], cb = columns[b];
        const double d = A.col(ca).segment(r0, rows).dot(A.col(cb).segment(r0, rows));
        H(ca, cb) += d;
        if (ca != cb) H(cb, ca) += d;
      }
  }
}

/// A' A.
inline Eigen::MatrixXd tall_gram(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  std::vector<int> all(static_cast<std::size_t>(A.cols()));
  std::iota(all.begin(), all.end(), 0);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(A.cols(), A.cols());
  add_tall_gram(A, all, H);
  return H;
}

}  // namespace emadiag

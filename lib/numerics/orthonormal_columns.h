#pragma once
// An orthonormal basis of a matrix's column space, rank-revealing: the projections of explain's
// score tests (workbench/explain.h, misfit_shapes.h) are built on it.
#include <Eigen/Core>
#include <Eigen/QR>

namespace emadiag {

/// Orthonormal basis of the column space of A: columns scaled to unit norm first (so that the
/// rank threshold 1e-9 is relative to each column), then a column-pivoting Householder QR.
inline Eigen::MatrixXd orthonormal_columns(const Eigen::MatrixXd& A) {
  if (A.cols() == 0) return Eigen::MatrixXd(A.rows(), 0);
  Eigen::MatrixXd S = A;
  for (Eigen::Index j = 0; j < S.cols(); ++j)
    if (S.col(j).norm() > 0) S.col(j).normalize();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(S);
  qr.setThreshold(1e-9);
  return qr.householderQ() * Eigen::MatrixXd::Identity(S.rows(), qr.rank());
}

}  // namespace emadiag

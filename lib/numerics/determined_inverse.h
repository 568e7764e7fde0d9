#pragma once
// The pseudo-inverse of a symmetric positive semi-definite matrix (a Gauss-Newton J'J) from its
// eigensystem: directions whose eigenvalue is below 1e-12 of the largest carry no information
// and are left out (their inverse is 0).
#include <Eigen/Eigenvalues>
#include <algorithm>

namespace emadiag {

/// The eigenvalue at or below which a direction counts as undetermined.
inline double determined_cut(const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig) {
  return 1e-12 * std::max(eig.eigenvalues().maxCoeff(), 1e-300);
}

/// V diag(1/l on determined directions, 0 elsewhere) V'.
inline Eigen::MatrixXd determined_inverse(
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>& eig) {
  const Eigen::VectorXd inv = eig.eigenvalues().unaryExpr(
      [cut = determined_cut(eig)](double l) { return l > cut ? 1.0 / l : 0.0; });
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace emadiag

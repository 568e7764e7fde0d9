#pragma once
// The pseudo-inverse of a symmetric positive semi-definite matrix (a Gauss-Newton J'J) from its
// eigensystem: directions whose eigenvalue is below 1e-12 of the largest carry no information
// and are left out (their inverse is 0).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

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

/// A symmetric positive semi-definite H seen through D H D, D = diag(H)^-1/2 (1 where a column
/// has no information at all): its unit diagonal makes the eigenvalues measure collinearity
/// alone (at most n), whatever the columns' scales. Judged on H itself, the cut follows the
/// best-determined column (doc/decisions.md §50).
struct NormalizedGram {
  Eigen::VectorXd d;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;  ///< of D H D

  explicit NormalizedGram(const Eigen::MatrixXd& H)
      : d(H.diagonal().unaryExpr([](double h) { return h > 0.0 ? 1.0 / std::sqrt(h) : 1.0; })),
        eig(d.asDiagonal() * H * d.asDiagonal()) {}
  /// D (D H D)^+ D: H's pseudo-inverse on the determined directions.
  Eigen::MatrixXd determined_inverse() const {
    return d.asDiagonal() * emadiag::determined_inverse(eig) * d.asDiagonal();
  }
  /// D (sum over the undetermined directions v of 1e300 v v') D: added to determined_inverse(),
  /// it gives the parameters that take part in an undetermined direction ~1e150 standard errors
  /// (correlations of +-1 among them), and the others theirs. Components of such a direction
  /// below 1e-6 are the eigensolver's round-off, not a part: kept, they gave every parameter of a
  /// fit with one undetermined pair that error.
  Eigen::MatrixXd undetermined_part() const {
    const Eigen::Index n = eig.eigenvalues().size();
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index k = 0; k < n; ++k) {
      if (eig.eigenvalues()[k] > determined_cut(eig)) continue;
      const Eigen::VectorXd v =
          (eig.eigenvectors().col(k).array().abs() >= 1e-6).select(eig.eigenvectors().col(k), 0.0);
      out += 1e300 * v * v.transpose();
    }
    return d.asDiagonal() * out * d.asDiagonal();
  }
  /// determined_inverse() + undetermined_part(): H^-1 where H determines, "infinite" elsewhere.
  Eigen::MatrixXd covariance() const { return determined_inverse() + undetermined_part(); }
};

}  // namespace emadiag

#include "estimation/row_influence.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "lib/error.h"
#include "lib/numerics/determined_inverse.h"

namespace emadiag {

FewRowsInfluence influence_of_few_rows(const Eigen::MatrixXd& J, const Eigen::VectorXd& r,
                                       const Eigen::MatrixXd& H, int k) {
  const Eigen::Index m = J.rows(), n = J.cols();
  EMADIAG_CHECK(r.size() == m && H.rows() == n && H.cols() == n && k >= 1 && k < m,
                "influence: sizes");
  // columns of very different scales: H's pseudo-inverse through its unit-diagonal form
  const NormalizedGram h(H);
  const Eigen::VectorXd& d = h.d;
  const Eigen::MatrixXd JG = J * h.determined_inverse();
  const Eigen::VectorXd leverage = JG.cwiseProduct(J).rowwise().sum();
  FewRowsInfluence out;
  out.rows = k;
  out.shift = Eigen::VectorXd::Constant(n, NAN);
  out.first.assign(static_cast<std::size_t>(n), 0);
  const Eigen::ArrayXd damping = (1.0 - leverage.array()).max(1e-12).inverse() * r.array();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(m));
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::ArrayXd dfbeta = (JG.col(j).array() * damping).abs();
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::partial_sort(order.begin(), order.begin() + k, order.end(),
                      [&](Eigen::Index a, Eigen::Index b) { return dfbeta[a] > dfbeta[b]; });
    out.first[static_cast<std::size_t>(j)] = order[0];
    Eigen::MatrixXd HS = H;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (int s = 0; s < k; ++s) {
      const Eigen::Index i = order[static_cast<std::size_t>(s)];
      HS.noalias() -= J.row(i).transpose() * J.row(i);
      g += J.row(i).transpose() * r[i];
    }
    // Without S the parameter must still be determined: H_S positive definite (scaled).
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(d.asDiagonal() * HS * d.asDiagonal());
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
        ldlt.vectorD().minCoeff() <= 1e-12 * ldlt.vectorD().maxCoeff())
      continue;
    out.shift[j] = (d.asDiagonal() * ldlt.solve(d.asDiagonal() * g))[j];
  }
  return out;
}

}  // namespace emadiag

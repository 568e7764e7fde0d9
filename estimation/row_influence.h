#pragma once
// How much a least-squares estimate rests on a few rows.
//
// At a solution of min 1/2 |r(p)|^2 the normal equations hold, J' r = 0. Leaving out the rows S
// moves the linearized solution by
//
//   delta = (J'J - J_S' J_S)^-1 J_S' r_S
//
// (for one row i this is Belsley, Kuh and Welsch's DFBETA, G J_i' r_i / (1 - h_ii) with
// G = (J'J)^-1 and the leverage h_ii = J_i G J_i'). The standard errors assume the model is right
// everywhere; a parameter that the few rows where it is not carry can be many standard errors
// away from where the rest of the recording puts it while its standard error looks small. For
// each parameter, S is its k most influential rows one by one (|DFBETA|), and delta is taken for
// them together.
#include <Eigen/Core>
#include <vector>

namespace emadiag {

struct FewRowsInfluence {
  int rows = 0;                     ///< k, the rows left out per parameter
  Eigen::VectorXd shift;            ///< per parameter; NaN: not determined without those rows
  std::vector<Eigen::Index> first;  ///< per parameter, its most influential row
};

/// J (m x n) and r (m) at the solution; J'J as the problem forms it (H, n x n); k rows per
/// parameter (1 <= k < m).
FewRowsInfluence influence_of_few_rows(const Eigen::MatrixXd& J, const Eigen::VectorXd& r,
                                       const Eigen::MatrixXd& H, int k);

}  // namespace emadiag

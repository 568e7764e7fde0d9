#pragma once
// Linear state-space models and their exact discretization.
//
// Continuous:  x' = A x + B u + w,   E[w w'] = Qc delta(t)
// Discrete:    x[k+1] = Phi x[k] + Gamma u[k] + w[k],   E[w w'] = Qd,   y[k] = C x[k] + D u[k] +
// v[k] with a zero-order hold on u over the step h:
//   Phi = exp(A h),  Gamma = int_0^h exp(A s) ds B        (one exponential of [[A, B], [0, 0]] h)
//   Qd = int_0^h exp(A s) Qc exp(A' s) ds                 (Van Loan 1978: exponential of
//                                                          [[-A, Qc], [0, A']] h = [[., Phi^-1 Qd],
//                                                          [0, Phi']])
// Sizes are fixed at compile time where the model is known (N states, M inputs, P outputs).
#include <Eigen/Core>

namespace emadiag {

template <int N, int M, int P>
struct ContinuousStateSpace {
  Eigen::Matrix<double, N, N> A;
  Eigen::Matrix<double, N, M> B;
  Eigen::Matrix<double, P, N> C;
  Eigen::Matrix<double, P, M> D;
};

template <int N, int M, int P>
struct DiscreteStateSpace {
  Eigen::Matrix<double, N, N> A;  ///< Phi
  Eigen::Matrix<double, N, M> B;  ///< Gamma
  Eigen::Matrix<double, P, N> C;
  Eigen::Matrix<double, P, M> D;
  Eigen::Matrix<double, N, N> Q;  ///< process noise covariance of one step
  double dt = 0.0;                ///< step [s]
};

/// Exact ZOH discretization with Van Loan's process noise; h > 0.
template <int N, int M, int P>
DiscreteStateSpace<N, M, P> discretize(const ContinuousStateSpace<N, M, P>& c,
                                       const Eigen::Matrix<double, N, N>& Qc, double h);

/// exp(M) of a square dynamic matrix (Pade approximant with scaling and squaring).
Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& M);

}  // namespace emadiag

#include "observers/state_space_impl.h"

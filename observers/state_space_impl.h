#pragma once
// Template definitions of state_space.h.
#include "observers/state_space.h"

namespace emadiag {

template <int N, int M, int P>
DiscreteStateSpace<N, M, P> discretize(const ContinuousStateSpace<N, M, P>& c,
                                       const Eigen::Matrix<double, N, N>& Qc, double h) {
  const Eigen::Index n = c.A.rows(), m = c.B.cols();
  Eigen::MatrixXd zoh = Eigen::MatrixXd::Zero(n + m, n + m);
  zoh.topLeftCorner(n, n) = c.A * h;
  zoh.topRightCorner(n, m) = c.B * h;
  const Eigen::MatrixXd ez = matrix_exponential(zoh);
  Eigen::MatrixXd vl = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  vl.topLeftCorner(n, n) = -c.A * h;
  vl.topRightCorner(n, n) = Qc * h;
  vl.bottomRightCorner(n, n) = c.A.transpose() * h;
  const Eigen::MatrixXd ev = matrix_exponential(vl);
  DiscreteStateSpace<N, M, P> d;
  d.A = ez.topLeftCorner(n, n);
  d.B = ez.topRightCorner(n, m);
  d.C = c.C;
  d.D = c.D;
  const Eigen::MatrixXd phi = ev.bottomRightCorner(n, n).transpose();
  const Eigen::MatrixXd q = phi * ev.topRightCorner(n, n);
  d.Q = 0.5 * (q + q.transpose());  // symmetric to the last bit
  d.dt = h;
  return d;
}

}  // namespace emadiag

#pragma once
// Parity space residual generator (Chow & Willsky 1984) for a discrete LTI system
//   x[k+1] = A x[k] + B u[k],   y[k] = C x[k] + D u[k].
// Stacking s + 1 samples, Y = O_s x[k-s] + T_s U with
//   O_s = [C; C A; ...; C A^s]                         (extended observability matrix)
//   T_s = block lower-triangular Toeplitz of D, C B, C A B, ..., C A^(s-1) B.
// Any W with W O_s = 0 removes the unknown state: r[k] = W (Y - T_s U) is zero without faults and
// noise, whatever the state. W's rows are an orthonormal basis of the left null space of O_s (from
// the SVD), so their count is p (s + 1) - rank(O_s). An additive sensor fault f on output j,
// constant over the window, gives r = W (1 (x) e_j) f: the fault's direction in parity space.
#include <Eigen/Core>
#include <deque>

namespace emadiag {

class ParitySpaceResidual {
 public:
  ParitySpaceResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                      const Eigen::MatrixXd& D, int order);

  /// Adds y[k], u[k]; true once s + 1 samples are held, and then residual() is r[k].
  bool push(const Eigen::VectorXd& y, const Eigen::VectorXd& u);
  const Eigen::VectorXd& residual() const { return r_; }

  const Eigen::MatrixXd& W() const { return W_; }
  const Eigen::MatrixXd& observability() const { return O_; }
  const Eigen::MatrixXd& toeplitz() const { return T_; }
  /// W (1_{s+1} (x) e_j): the residual of a unit bias on output j.
  Eigen::VectorXd sensor_fault_direction(int output) const;
  int order() const { return s_; }

 private:
  int s_, p_, m_;
  Eigen::MatrixXd O_, T_, W_;
  std::deque<Eigen::VectorXd> y_, u_;
  Eigen::VectorXd r_;
};

}  // namespace emadiag

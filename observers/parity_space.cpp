#include "observers/parity_space.h"

#include <Eigen/SVD>

#include "lib/error.h"

namespace emadiag {

ParitySpaceResidual::ParitySpaceResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& C, const Eigen::MatrixXd& D,
                                         int order)
    : s_(order), p_(static_cast<int>(C.rows())), m_(static_cast<int>(B.cols())) {
  const auto n = A.rows();
  EMADIAG_CHECK(order >= 0 && A.cols() == n && B.rows() == n && C.cols() == n && D.rows() == p_ &&
                    D.cols() == m_,
                "parity space dimensions");
  const int rows = p_ * (s_ + 1);
  O_.resize(rows, n);
  T_ = Eigen::MatrixXd::Zero(rows, m_ * (s_ + 1));
  Eigen::MatrixXd CA = C;                  // C A^i
  std::vector<Eigen::MatrixXd> markov{D};  // D, CB, CAB, ...
  for (int i = 0; i <= s_; ++i) {
    O_.middleRows(i * p_, p_) = CA;
    if (i < s_) markov.push_back(CA * B);
    CA = CA * A;
  }
  for (int i = 0; i <= s_; ++i)
    for (int j = 0; j <= i; ++j)
      T_.block(i * p_, j * m_, p_, m_) = markov[static_cast<std::size_t>(i - j)];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(O_, Eigen::ComputeFullU);
  const double tol =
      1e-12 * std::max(1.0, svd.singularValues().size() ? svd.singularValues()(0) : 0.0);
  int rank = 0;
  for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i)
    rank += svd.singularValues()(i) > tol;
  W_ = svd.matrixU().rightCols(rows - rank).transpose();
}

bool ParitySpaceResidual::push(const Eigen::VectorXd& y, const Eigen::VectorXd& u) {
  EMADIAG_CHECK(y.size() == p_ && u.size() == m_, "parity space sample sizes");
  y_.push_back(y);
  u_.push_back(u);
  if (static_cast<int>(y_.size()) > s_ + 1) {
    y_.pop_front();
    u_.pop_front();
  }
  if (static_cast<int>(y_.size()) < s_ + 1) return false;
  Eigen::VectorXd Y(p_ * (s_ + 1)), U(m_ * (s_ + 1));
  for (int i = 0; i <= s_; ++i) {
    Y.segment(i * p_, p_) = y_[static_cast<std::size_t>(i)];
    U.segment(i * m_, m_) = u_[static_cast<std::size_t>(i)];
  }
  r_ = W_ * (Y - T_ * U);
  return true;
}

Eigen::VectorXd ParitySpaceResidual::sensor_fault_direction(int output) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(p_ * (s_ + 1));
  for (int i = 0; i <= s_; ++i) f(i * p_ + output) = 1.0;
  return W_ * f;
}

}  // namespace emadiag

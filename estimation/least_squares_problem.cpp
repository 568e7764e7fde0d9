#include <cmath>

#include "estimation/least_squares.h"
#include "lib/numerics/tall_gram.h"

namespace emadiag {

namespace {

// The central-difference step for a parameter at value v.
double difference_step(double v) {
  return 1e-6 * std::max(std::abs(v), 1e-8);
}

}  // namespace

bool LeastSquaresProblem::finite_difference_jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r,
                                                     Eigen::MatrixXd& J) const {
  if (!residuals(p, r)) return false;
  J.resize(r.size(), p.size());
  Eigen::VectorXd q = p, rp, rm;
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    const double h = difference_step(p[j]);
    q[j] = p[j] + h;
    if (!residuals(q, rp)) return false;
    q[j] = p[j] - h;
    if (!residuals(q, rm)) return false;
    q[j] = p[j];
    J.col(j) = (rp - rm) / (2.0 * h);
  }
  return true;
}

Eigen::MatrixXd LeastSquaresProblem::normal_matrix(const Eigen::MatrixXd& J) const {
  return tall_gram(J);
}

Eigen::VectorXd LeastSquaresProblem::finite_difference_cost_term_gradient(
    const Eigen::VectorXd& p) const {
  Eigen::VectorXd g(p.size()), q = p;
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    const double h = difference_step(p[j]);
    q[j] = p[j] + h;
    const double up = cost_term(q, nullptr, nullptr);
    q[j] = p[j] - h;
    g[j] = (up - cost_term(q, nullptr, nullptr)) / (2.0 * h);
    q[j] = p[j];
  }
  return g;
}

double LeastSquaresProblem::cost_term(const Eigen::VectorXd& p, Eigen::VectorXd* gradient,
                                      Eigen::MatrixXd* hessian) const {
  if (gradient) gradient->setZero(p.size());
  if (hessian) hessian->setZero(p.size(), p.size());
  return 0.0;
}

bool LeastSquaresProblem::jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r,
                                   Eigen::MatrixXd& J) const {
  return finite_difference_jacobian(p, r, J);
}

}  // namespace emadiag

#include "estimation/least_squares.h"

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>

#include "estimation/global_start.h"
#include "lib/error.h"
#include "lib/numerics/determined_inverse.h"
#include "lib/numerics/tall_gram.h"

namespace emadiag {

namespace {

// S J' J S with S = diag(scale): the Gauss-Newton Hessian in the scaled variables, without a
// scaled copy of J.
Eigen::MatrixXd scaled_normal_matrix(const LeastSquaresProblem& problem, const Eigen::MatrixXd& J,
                                     const Eigen::VectorXd& scale) {
  return scale.asDiagonal() * problem.normal_matrix(J) * scale.asDiagonal();
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Ipopt's view of the problem: z = p / scale; caches r and J for the last point.
class LeastSquaresNlp : public Ipopt::TNLP {
 public:
  LeastSquaresNlp(const LeastSquaresProblem& problem, const Eigen::VectorXd& start,
                  const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                  const Eigen::VectorXd& scale, const LeastSquaresOptions& options,
                  LeastSquaresSummary& summary)
      : problem_(problem),
        start_(start),
        lower_(lower),
        upper_(upper),
        scale_(scale),
        options_(options),
        summary_(summary),
        n_(problem.parameter_count()) {
    best_ = start;
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = n_;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n_ * (n_ + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number*, Ipopt::Number*) override {
    for (Ipopt::Index j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(lower_[j]) && std::abs(lower_[j]) < kNoBound ? lower_[j] / scale_[j]
                                                                          : -kNoBound;
      x_u[j] = std::isfinite(upper_[j]) && std::abs(upper_[j]) < kNoBound ? upper_[j] / scale_[j]
                                                                          : kNoBound;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (Ipopt::Index j = 0; j < n; ++j) x[j] = start_[j] / scale_[j];
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& f) override {
    if (!evaluate(n, x, new_x, false)) return false;
    f = cost_;
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* g) override {
    if (!evaluate(n, x, new_x, true)) return false;
    const Eigen::VectorXd grad = gradient_.cwiseProduct(scale_);
    for (Ipopt::Index j = 0; j < n; ++j) g[j] = grad[j];
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override {
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      Ipopt::Index k = 0;
      for (Ipopt::Index i = 0; i < n; ++i)
        for (Ipopt::Index j = 0; j <= i; ++j) iRow[k] = i, jCol[k] = j, ++k;
      return true;
    }
    if (!evaluate(n, x, new_x, true)) return false;
    // Gauss-Newton: J' J (and the cost term's) in the scaled variables.
    const Eigen::MatrixXd H = scaled_normal_matrix(problem_, J_, scale_) +
                              scale_.asDiagonal() * term_hessian_ * scale_.asDiagonal();
    if (options_.standard_error_tolerance > 0.0) hessian_.compute(H), have_hessian_ = true;
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < n; ++i)
      for (Ipopt::Index j = 0; j <= i; ++j) values[k++] = obj_factor * H(i, j);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    summary_.iterations = iter;
    if (!(options_.standard_error_tolerance > 0.0) || !have_hessian_ || !have_j_) return true;
    // The Gauss-Newton step from here, d = H^-1 g, has the squared length g' H^-1 g / s^2 in the
    // metric of the covariance s^2 H^-1: the distance to the optimum in standard errors. (H is the
    // previous iterate's: the callback comes before this iterate's Hessian.)
    const int dof = problem_.active_residual_count() - n_;
    if (dof <= 0) return true;
    const Eigen::VectorXd g = gradient_.cwiseProduct(scale_);
    const double s2 = residual_norm2_ / dof;
    const double step2 = g.dot(hessian_.solve(g));
    const double tol = options_.standard_error_tolerance;
    if (!(std::isfinite(step2) && step2 >= 0.0 && step2 <= tol * tol * s2)) return true;
    summary_.step_standard_errors = std::sqrt(step2 / s2);
    return false;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number*,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {}

  /// Evaluates the start (the NLP's cache keeps it for Ipopt); false when it is not finite.
  bool evaluate_start(double& cost) {
    const Eigen::VectorXd z = start_.cwiseQuotient(scale_);
    if (!evaluate(n_, z.data(), true, false)) return false;
    cost = cost_;
    return true;
  }
  const Eigen::VectorXd& best() const { return best_; }
  double best_cost() const { return best_cost_; }
  /// Hands over the last residuals, Jacobian and cost-term Hessian when they were evaluated at p,
  /// else false.
  bool take_jacobian_at(const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J,
                        Eigen::MatrixXd& T) {
    if (!have_j_ || p_.size() != p.size() || p_ != p) return false;
    r.swap(r_);
    J.swap(J_);
    T.swap(term_hessian_);
    have_r_ = have_j_ = false;
    return true;
  }

 private:
  // Ipopt's new_x says "another vector", not "another point": at the start it asks twice for
  // the gradient at the same x with new_x set. The cache is kept when the point is the same.
  bool evaluate(Ipopt::Index n, const Ipopt::Number* x, bool new_x, bool need_jacobian) {
    if (new_x || !have_r_) {
      Eigen::VectorXd p(n);
      for (Ipopt::Index j = 0; j < n; ++j) p[j] = x[j] * scale_[j];
      if (!have_r_ || p != p_) {
        // The previous point was a trial point if it came first by cost; it was accepted if Ipopt
        // then asked for its gradient.
        if (trial_point_) speculate_ = jacobian_asked_;
        trial_point_ = !need_jacobian;
        jacobian_asked_ = false;
        have_r_ = have_j_ = false;
        p_.swap(p);
      }
    }
    jacobian_asked_ = jacobian_asked_ || need_jacobian;
    // A Gauss-Newton step is usually accepted whole, and then Ipopt asks for the Jacobian at the
    // trial point right after its cost: while trial points keep being accepted, the cost comes
    // from an exact Jacobian pass (which yields r too), saving the residual-only pass.
    const bool speculative = !need_jacobian && !have_r_ && speculate_ &&
                             options_.derivatives == Derivatives::kExact &&
                             options_.hessian == HessianApproximation::kGaussNewton;
    if ((need_jacobian || speculative) && !have_j_) {
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = options_.derivatives == Derivatives::kExact
                          ? problem_.jacobian(p_, r_, J_)
                          : problem_.finite_difference_jacobian(p_, r_, J_);
      summary_.jacobian_seconds += seconds_since(t0);
      ++summary_.jacobian_evaluations;
      // A non-finite entry of J makes its column's gradient entry non-finite (r is finite):
      // checking J' r saves a pass over J, which is memory-bound at this size.
      if (!ok) return false;
      Eigen::VectorXd term_gradient;
      if (!take_cost(problem_.cost_term(p_, &term_gradient, &term_hessian_))) return false;
      gradient_.noalias() = J_.transpose() * r_;
      gradient_ += term_gradient;
      have_j_ = gradient_.allFinite();
      if (!have_j_ && need_jacobian) return false;
    } else if (!have_r_) {
      ++summary_.cost_evaluations;
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = problem_.residuals(p_, r_);
      summary_.residual_seconds += seconds_since(t0);
      if (!ok || !take_cost(problem_.cost_term(p_, nullptr, nullptr))) return false;
    }
    return true;
  }
  // The cost of the new residuals plus the problem's term (a non-finite r gives a non-finite
  // cost: no separate check), and the best point so far.
  bool take_cost(double term) {
    residual_norm2_ = r_.squaredNorm();
    cost_ = 0.5 * residual_norm2_ + term;
    if (!std::isfinite(cost_)) return false;
    have_r_ = true;
    if (cost_ < best_cost_) best_cost_ = cost_, best_ = p_;
    return true;
  }

  const LeastSquaresProblem& problem_;
  Eigen::VectorXd start_, lower_, upper_, scale_;
  const LeastSquaresOptions& options_;
  LeastSquaresSummary& summary_;
  int n_;
  Eigen::VectorXd p_, r_, best_, gradient_;  // gradient_ = J' r at p_ (with J_)
  Eigen::MatrixXd J_, term_hessian_;         // term_hessian_: the cost term's, at p_ (with J_)
  Eigen::LDLT<Eigen::MatrixXd> hessian_;     // the last Gauss-Newton Hessian Ipopt asked for
  bool have_hessian_ = false;
  double cost_ = 0, best_cost_ = std::numeric_limits<double>::infinity();
  double residual_norm2_ = 0;  // |r|^2 at p_ (with r_)
  bool have_r_ = false, have_j_ = false;
  bool trial_point_ = false, jacobian_asked_ = false, speculate_ = true;
};

SolverStatus status_of(Ipopt::ApplicationReturnStatus s) {
  using S = Ipopt::ApplicationReturnStatus;
  switch (s) {
    case S::Solve_Succeeded:
      return SolverStatus::converged;
    case S::Solved_To_Acceptable_Level:
      return SolverStatus::converged_acceptable;
    case S::Maximum_Iterations_Exceeded:
    case S::Maximum_CpuTime_Exceeded:
      return SolverStatus::iteration_limit;
    case S::Search_Direction_Becomes_Too_Small:
    case S::Restoration_Failed:
    case S::Feasible_Point_Found:
    case S::User_Requested_Stop:
      return SolverStatus::no_progress;
    case S::Infeasible_Problem_Detected:
      return SolverStatus::infeasible_bounds;
    default:
      return SolverStatus::numerical_failure;
  }
}

std::string status_words(Ipopt::ApplicationReturnStatus s) {
  using S = Ipopt::ApplicationReturnStatus;
  switch (s) {
    case S::Solve_Succeeded:
      return "converged: the optimality tolerance was met";
    case S::Solved_To_Acceptable_Level:
      return "converged to Ipopt's acceptable (looser) tolerance";
    case S::Maximum_Iterations_Exceeded:
      return "stopped at the iteration limit before converging";
    case S::Maximum_CpuTime_Exceeded:
      return "stopped at the time limit before converging";
    case S::Search_Direction_Becomes_Too_Small:
      return "stopped: the search direction became too small";
    case S::Restoration_Failed:
      return "failed: the line search could not make progress (restoration failed)";
    case S::Error_In_Step_Computation:
      return "failed: error in the step computation";
    case S::Invalid_Number_Detected:
      return "failed: the model gave a non-finite value (simulation diverged)";
    case S::Infeasible_Problem_Detected:
      return "failed: the bounds are infeasible";
    default:
      return fmt::format("stopped with Ipopt status {}", static_cast<int>(s));
  }
}

// Standard errors, correlations and the eigensystem of the normalized J'J at the solution, from
// r, J and the cost term's Gauss-Newton Hessian T there (unscaled).
void fill_uncertainty(const LeastSquaresProblem& problem, const Eigen::VectorXd& r,
                      const Eigen::MatrixXd& J, const Eigen::MatrixXd& T,
                      const Eigen::VectorXd& scale, LeastSquaresSummary& s) {
  const auto n = static_cast<int>(J.cols());
  const int m = problem.active_residual_count();
  s.degrees_of_freedom = m - n;
  s.residual_variance = s.degrees_of_freedom > 0 ? r.squaredNorm() / s.degrees_of_freedom : NAN;
  // Undetermined directions are judged on the unit-diagonal J'J (NormalizedGram): on the
  // magnitude-scaled one the cut followed the nuisance initial temperatures (300 K known to
  // millikelvin, eigenvalue 2e12), and a friction direction with 0.8 (a standard error of
  // 0.006 N m) fell under it, giving every parameter of a 10 s fit 1e145.
  const Eigen::MatrixXd B = scaled_normal_matrix(problem, J, scale);
  const NormalizedGram b(B);
  s.jtj_eigenvalues = b.eig.eigenvalues();
  s.jtj_eigenvectors = b.eig.eigenvectors();
  const Eigen::MatrixXd B_inv = b.covariance();
  Eigen::MatrixXd cov_s;
  if (T.size() == 0 || !T.allFinite() || T.isZero(0.0)) {
    cov_s = B_inv;
  } else {
    // The cost term changes the estimator: its curvature is A = J'J + T, while the gradient's
    // noise is still J'r's, with covariance s^2 J'J. The sandwich A^-1 J'J A^-1 is its
    // covariance; where T cancels most of J'J's curvature in a direction (the part of it that
    // the inputs' noise makes), a small J'J-only standard error would claim what the
    // compensated fit cannot deliver.
    const NormalizedGram a(B + scale.asDiagonal() * T * scale.asDiagonal());
    const Eigen::MatrixXd A_inv = a.determined_inverse();
    cov_s = A_inv * B * A_inv + a.undetermined_part();
    s.standard_errors_without_term =
        (s.residual_variance * B_inv.diagonal()).cwiseMax(0.0).cwiseSqrt();
    s.standard_errors_without_term.array() *= scale.array();
  }
  const Eigen::MatrixXd cov = s.residual_variance * scale.asDiagonal() * cov_s * scale.asDiagonal();
  s.standard_errors = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.correlation = cov;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s.correlation(i, j) = cov(i, j) / (s.standard_errors[i] * s.standard_errors[j]);
}

// The first parameter whose lower bound lies above its upper one, in words; empty if none does.
std::string crossed_bounds(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  for (int j = 0; j < lower.size(); ++j)
    if (!(lower[j] <= upper[j]))
      return fmt::format("parameter {} has lower bound {} above its upper bound {}", j, lower[j],
                         upper[j]);
  return {};
}

// Each parameter's scale for the solver: the user's, else the start's magnitude, floored at a
// thousandth of a finite bound interval (a parameter that starts at 0 still moves).
Eigen::VectorXd parameter_scales(const Eigen::VectorXd& start, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, const LeastSquaresOptions& options) {
  Eigen::VectorXd scale(start.size());
  for (int j = 0; j < start.size(); ++j) {
    if (j < static_cast<int>(options.scale.size())) {
      scale[j] = options.scale[j];
      continue;
    }
    const bool bounded = std::abs(lower[j]) < kNoBound && std::abs(upper[j]) < kNoBound;
    scale[j] = std::max(std::abs(start[j]), bounded ? 1e-3 * (upper[j] - lower[j]) : 1e-12);
    if (!(scale[j] > 0)) scale[j] = 1.0;
  }
  return scale;
}

void set_ipopt_options(Ipopt::IpoptApplication& app, const LeastSquaresOptions& options) {
  Ipopt::OptionsList& o = *app.Options();
  o.SetIntegerValue("print_level", options.print_level);
  o.SetStringValue("sb", "yes");  // no banner
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("max_cpu_time", options.max_seconds);
  o.SetStringValue("hessian_approximation", options.hessian == HessianApproximation::kGaussNewton
                                                ? "exact"
                                                : "limited-memory");
  if (options.objective_scale > 0.0) {
    o.SetStringValue("nlp_scaling_method", "none");
    o.SetNumericValue("obj_scaling_factor", options.objective_scale);
  }
  if (options.acceptable_cost_change > 0.0) {
    // Bounds mostly inactive: start the barrier small and keep it there (the adaptive rule picks
    // mu ~ 1 from the first iterate and spends a dozen iterations climbing back down), and stop
    // once the cost stops moving.
    o.SetStringValue("mu_strategy", "monotone");
    o.SetNumericValue("mu_init", 1e-6);
    o.SetNumericValue("bound_push", 1e-6);
    o.SetNumericValue("bound_frac", 1e-6);
    o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    o.SetIntegerValue("acceptable_iter", 3);
    o.SetNumericValue("acceptable_obj_change_tol", options.acceptable_cost_change);
    // Solves of the small (n x n) step system are accurate without Ipopt's residual checks and
    // iterative refinement, each of which is a call into MUMPS.
    o.SetStringValue("fast_step_computation", "yes");
  } else {
    o.SetStringValue("mu_strategy", "adaptive");
  }
}

}  // namespace

LeastSquaresSummary solve_least_squares(const LeastSquaresProblem& problem,
                                        const Eigen::VectorXd& start, const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper,
                                        const LeastSquaresOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = problem.parameter_count();
  if (start.size() != n || lower.size() != n || upper.size() != n)
    throw InputError(
        fmt::format("least squares: {} parameters but start/lower/upper of sizes {}/{}/{}", n,
                    start.size(), lower.size(), upper.size()));
  LeastSquaresSummary s;
  s.parameters = start;
  if (std::string crossed = crossed_bounds(lower, upper); !crossed.empty()) {
    s.status = SolverStatus::infeasible_bounds;
    s.message = "failed: " + crossed;
    return s;
  }
  const Eigen::VectorXd scale = parameter_scales(start, lower, upper, options);
  // The start's cost through the NLP's cache: with exact Gauss-Newton that is a Jacobian pass,
  // and the Jacobian is the first thing Ipopt asks for.
  Eigen::VectorXd x0 = start.cwiseMax(lower).cwiseMin(upper), r;
  Ipopt::SmartPtr<LeastSquaresNlp> nlp =
      new LeastSquaresNlp(problem, x0, lower, upper, scale, options, s);
  if (!nlp->evaluate_start(s.initial_cost)) {
    s.status = SolverStatus::invalid_start;
    s.message = "failed: the model gave a non-finite value at the starting point";
    return s;
  }
  if (options.global_start) {
    const Eigen::VectorXd g = detail::global_start(problem, x0, lower, upper, scale, options, s);
    if (s.global_cost < s.initial_cost)
      nlp = new LeastSquaresNlp(problem, g, lower, upper, scale, options, s);
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  set_ipopt_options(*app, options);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    s.status = SolverStatus::solver_unavailable;
    s.message = "failed: Ipopt could not initialize";
    return s;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  const bool step_stop = status == Ipopt::User_Requested_Stop && s.step_standard_errors >= 0.0;
  s.status = step_stop ? SolverStatus::converged_step : status_of(status);
  s.ipopt_status = static_cast<int>(status);
  s.message = step_stop ? fmt::format(
                              "converged: the next Gauss-Newton step is {:.2g} standard "
                              "errors long",
                              s.step_standard_errors)
                        : status_words(status);
  s.parameters = nlp->best();
  s.final_cost = nlp->best_cost();

  // Uncertainty at the best point (usually the last iterate, whose Jacobian Ipopt already has).
  Eigen::MatrixXd J, T;  // T: the cost term's Gauss-Newton Hessian
  const bool taken = nlp->take_jacobian_at(s.parameters, r, J, T);
  if ((taken || problem.jacobian(s.parameters, r, J)) && J.allFinite()) {
    Eigen::VectorXd term_gradient;
    if (!taken) problem.cost_term(s.parameters, &term_gradient, &T);
    fill_uncertainty(problem, r, J, T, scale, s);
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

std::string LeastSquaresSummary::report() const {
  return fmt::format(
      "{} after {} iterations ({} cost and {} Jacobian evaluations, {} global), cost {:.6g} -> "
      "{:.6g}, "
      "{:.2f} s",
      message, iterations, cost_evaluations, jacobian_evaluations, global_evaluations, initial_cost,
      final_cost, seconds);
}

std::string_view to_string(SolverStatus status) {
  // In the enum's order (least_squares.h).
  static constexpr std::string_view kNames[] = {
      "converged",         "converged_acceptable", "converged_step",
      "iteration_limit",   "no_progress",          "numerical_failure",
      "infeasible_bounds", "invalid_start",        "solver_unavailable"};
  static_assert(std::size(kNames) ==
                static_cast<std::size_t>(SolverStatus::solver_unavailable) + 1);
  return kNames[static_cast<std::size_t>(status)];
}

}  // namespace emadiag

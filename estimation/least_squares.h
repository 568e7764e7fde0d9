#pragma once
// Bounded weighted nonlinear least squares with Ipopt, and NLopt for a global start.
//
//   minimize  f(p) = 1/2 |r(p)|^2 + g(p)   subject to  lower <= p <= upper
//
// r is already weighted (each residual divided by its noise sigma); g is an optional smooth term
// of the problem (none by default; the EMA identification's bias compensation is one), whose
// own Gauss-Newton curvature the problem supplies and the Hessian adds to J' J. Ipopt (interior
// point) solves it with the exact gradient J' r and, by default, the Gauss-Newton Hessian J' J (or
// Ipopt's limited-memory quasi-Newton). Parameters are scaled to O(1) as Ipopt's documentation
// advises: Ipopt sees z = p / scale. Optionally NLopt first searches the box globally under an
// evaluation budget (a derivative-free global method), and Ipopt starts from the best point it
// found.
//
// Uncertainty at the solution: s^2 = |r|^2 / (m - n) over the m rows that take part, Cov = s^2 (J'
// J)^-1 (pseudo-inverse when J'J is singular), standard errors sqrt(diag Cov), correlations Cov_ij
// / (se_i se_j).
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace emadiag {

class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int parameter_count() const = 0;
  virtual int residual_count() const = 0;
  /// Rows that take part in the fit (a problem that leaves rows out sets them to zero and counts
  /// them out here, for the degrees of freedom).
  virtual int active_residual_count() const { return residual_count(); }
  /// r(p); false when the model cannot be evaluated at p (a non-finite simulation).
  virtual bool residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const = 0;
  /// r(p) and J = dr/dp (m x n). The default is central finite differences of residuals().
  virtual bool jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) const;
  /// J' J (n x n), the Gauss-Newton Hessian. The default is the dense product; a problem whose
  /// Jacobian has known zero blocks may skip them.
  virtual Eigen::MatrixXd normal_matrix(const Eigen::MatrixXd& J) const;
  /// The extra term g(p) of the cost, and with `gradient` its gradient and its Gauss-Newton
  /// Hessian (n x n, added to J' J); NaN when it cannot be evaluated at p. The default is none:
  /// g = 0.
  virtual double cost_term(const Eigen::VectorXd& p, Eigen::VectorXd* gradient,
                           Eigen::MatrixXd* hessian) const;
  /// Finite differences whatever jacobian() does (for comparisons and checks).
  bool finite_difference_jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r,
                                  Eigen::MatrixXd& J) const;
  /// The gradient of cost_term() by the same central differences (for checks).
  Eigen::VectorXd finite_difference_cost_term_gradient(const Eigen::VectorXd& p) const;
};

enum class HessianApproximation { kGaussNewton, kLimitedMemory };
enum class Derivatives { kExact, kFiniteDifference };

struct LeastSquaresOptions {
  int max_iterations = 200;    ///< Ipopt iterations
  double tolerance = 1e-10;    ///< Ipopt's tol (scaled KKT error)
  double max_seconds = 600.0;  ///< wall-time limit of Ipopt
  HessianApproximation hessian = HessianApproximation::kGaussNewton;
  Derivatives derivatives = Derivatives::kExact;
  bool global_start = false;     ///< run NLopt over the box first
  int global_evaluations = 300;  ///< NLopt's budget of cost evaluations
  unsigned global_seed = 1;      ///< NLopt's random seed
  /// Per-parameter scale; empty: max(|start|, 1e-3 (upper - lower)) with finite bounds, else
  /// |start|.
  std::vector<double> scale;
  int print_level = 0;  ///< Ipopt's print_level (0: silent)
  /// > 0: also stop (as "acceptable") once the relative cost change per iteration falls below
  /// this, with a small initial barrier; for large, well-scaled fits whose bounds are inactive.
  double acceptable_cost_change = 0.0;
  /// With acceptable_cost_change: the scaled KKT error below which that stop applies (Ipopt's
  /// acceptable_tol).
  double acceptable_tolerance = 1e-6;
  /// > 0: Ipopt's obj_scaling_factor, the objective's scale, fixed; 0: Ipopt's gradient-based
  /// rule, which scales the cost down only when the start's largest gradient exceeds 100. That
  /// rule makes the tolerances depend on the start: from far away (gradient 1e10) they are
  /// relative to the cost, from an optimum (a refit) absolute, and a cost of 10^4 then cannot
  /// meet them in round-off.
  double objective_scale = 0.0;
  /// > 0: also stop, as converged, at an iterate whose Gauss-Newton step d = H^-1 g would move
  /// the parameters by less than this many standard errors: d' Cov^-1 d = g' H^-1 g / s^2 (Cov =
  /// s^2 H^-1, H = J'J plus the cost term's, from the previous iterate). That distance is what
  /// an estimate's precision is measured in; near the optimum of a large fit the gradient is the
  /// difference of large, nearly equal sums, and Ipopt's absolute tests can then ask for more
  /// digits than round-off leaves (the line search backtracks for no decrease until its watchdog
  /// gives up). 0: only Ipopt's tests. Gauss-Newton only (limited-memory has no H).
  double standard_error_tolerance = 0.0;
};

/// A bound at or beyond this magnitude is none (Ipopt's nlp_lower/upper_bound_inf are 1e19).
constexpr double kNoBound = 1e20;

/// Why a solve stopped: Ipopt's return status, the step test, or why it did not run.
enum class SolverStatus {
  converged,             ///< Ipopt's optimality tolerance was met
  converged_acceptable,  ///< Ipopt's acceptable (looser) tolerance was met
  converged_step,        ///< the next Gauss-Newton step is below standard_error_tolerance
  iteration_limit,       ///< max_iterations or the time limit: the best point so far
  no_progress,           ///< the search direction became too small, or the line search failed
  numerical_failure,     ///< a non-finite value or an error in Ipopt's step computation
  infeasible_bounds,     ///< not run: a lower bound above its upper
  invalid_start,         ///< not run: the problem is not finite at the start
  solver_unavailable,    ///< not run: Ipopt could not initialize
};
/// The status's name, as in the enum ("iteration_limit").
std::string_view to_string(SolverStatus status);

struct LeastSquaresSummary {
  /// Why it stopped; Ceres' TerminationType. The default: nothing was solved.
  SolverStatus status = SolverStatus::solver_unavailable;
  /// Ipopt's ApplicationReturnStatus as an integer, when Ipopt ran (else 0 and not meaningful).
  int ipopt_status = 0;
  /// At an optimum: one of the three converged statuses.
  bool converged() const {
    return status == SolverStatus::converged || status == SolverStatus::converged_acceptable ||
           status == SolverStatus::converged_step;
  }
  /// The solver ran and `parameters` is a finite point it accepted as its best (converged, or
  /// stopped at a limit or for lack of progress): usable as an estimate, converged() or not
  /// (Ceres' IsSolutionUsable).
  bool is_usable() const {
    return converged() || status == SolverStatus::iteration_limit ||
           status == SolverStatus::no_progress;
  }
  /// When LeastSquaresOptions::standard_error_tolerance stopped the solve: the length of the
  /// step not taken, in standard errors; else -1.
  double step_standard_errors = -1.0;
  std::string message;  ///< why it stopped, in words
  int iterations = 0;
  int cost_evaluations = 0, jacobian_evaluations = 0, global_evaluations = 0;
  double initial_cost = 0, global_cost = 0, final_cost = 0;  ///< f = 1/2 |r|^2 + g
  double seconds = 0;                                        ///< wall time of the solve
  double residual_seconds = 0;  ///< of it, in the problem's residuals()
  double jacobian_seconds = 0;  ///< of it, in the problem's jacobian() (or finite differences)
  Eigen::VectorXd parameters;   ///< the best point found (also when not converged)
  /// From s^2 (J'J)^-1, or, when the problem has a cost term with Hessian T, from the sandwich
  /// s^2 (J'J + T)^-1 J'J (J'J + T)^-1 (the term changes the estimator's curvature, not the
  /// gradient's noise).
  Eigen::VectorXd standard_errors;
  /// With a cost term: what s^2 (J'J)^-1 alone would say (empty without a term). Where the ratio
  /// standard_errors / this is large, the term cancels much of a parameter's information.
  Eigen::VectorXd standard_errors_without_term;
  Eigen::MatrixXd correlation;
  /// Of J'J normalized to a unit diagonal (D J'J D, D = diag(J'J)^-1/2), ascending: 0 for an
  /// exact collinearity, n at most; directions below 1e-12 of the largest are undetermined
  /// (identifiability). Columns of eigenvectors in the same order, in D's coordinates.
  Eigen::VectorXd jtj_eigenvalues;
  Eigen::MatrixXd jtj_eigenvectors;
  double residual_variance = 0;  ///< s^2
  int degrees_of_freedom = 0;
  std::string report() const;
};

/// Solves; never throws for a numerical failure (status and message say what happened, the best
/// point so far is returned). InputError for inconsistent sizes or lower > upper.
LeastSquaresSummary solve_least_squares(const LeastSquaresProblem& problem,
                                        const Eigen::VectorXd& start, const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper,
                                        const LeastSquaresOptions& options = {});

}  // namespace emadiag

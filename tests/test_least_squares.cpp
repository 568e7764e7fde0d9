// The least-squares core (Ipopt, Gauss-Newton Hessian, exact derivatives) on NIST StRD nonlinear
// regression problems: certified parameters and standard deviations to 4 significant digits from
// both NIST starts (the criterion of Ceres Solver's NIST example), or an honest failure report.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <fstream>
#include <functional>
#include <regex>
#include <unsupported/Eigen/AutoDiff>

#include "estimation/least_squares.h"
#include "estimation/row_influence.h"
#include "lib/numerics/tall_gram.h"
#include "reference_data.h"

namespace emadiag {
namespace {

struct NistProblem {
  Eigen::MatrixXd starts;  // 2 x n
  Eigen::VectorXd certified, certified_sd, x, y;
  double certified_rss = 0;
};

NistProblem read_nist(const std::string& name) {
  std::ifstream in(testing::reference_path("nist_strd/" + name + ".dat"));
  if (!in) throw std::runtime_error("cannot read NIST file " + name);
  NistProblem p;
  std::vector<std::array<double, 4>> b;
  std::vector<std::pair<double, double>> data;
  std::string line;
  const std::regex param(R"(^\s*b\d+\s*=\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+))");
  int data_headers = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, param)) {
      b.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])});
    } else if (line.find("Residual Sum of Squares:") != std::string::npos) {
      p.certified_rss = std::stod(line.substr(line.find(':') + 1));
    } else if (line.rfind("Data:", 0) == 0) {
      ++data_headers;
    } else if (data_headers >= 2) {
      std::istringstream s(line);
      double yv, xv;
      if (s >> yv >> xv) data.emplace_back(yv, xv);
    }
  }
  const auto n = static_cast<Eigen::Index>(b.size());
  p.starts.resize(2, n);
  p.certified.resize(n);
  p.certified_sd.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    p.starts(0, j) = b[j][0], p.starts(1, j) = b[j][1], p.certified[j] = b[j][2],
                p.certified_sd[j] = b[j][3];
  }
  p.y.resize(data.size());
  p.x.resize(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) p.y[i] = data[i].first, p.x[i] = data[i].second;
  return p;
}

using Ad = Eigen::AutoDiffScalar<Eigen::VectorXd>;
// Models return Ad explicitly: a lambda returning an AutoDiff expression would hand back a
// template that refers to its own dead locals.
using Model = std::function<Ad(const std::vector<Ad>& b, double x)>;

// r_i = y_i - f(x_i; b), with the Jacobian by forward-mode AD.
class NistRegression : public LeastSquaresProblem {
 public:
  NistRegression(const NistProblem& p, Model f) : p_(p), f_(std::move(f)) {}
  int parameter_count() const override { return static_cast<int>(p_.certified.size()); }
  int residual_count() const override { return static_cast<int>(p_.y.size()); }
  bool residuals(const Eigen::VectorXd& b, Eigen::VectorXd& r) const override {
    Eigen::MatrixXd J;
    return jacobian(b, r, J);
  }
  bool jacobian(const Eigen::VectorXd& b, Eigen::VectorXd& r, Eigen::MatrixXd& J) const override {
    const auto n = b.size();
    std::vector<Ad> ad;
    for (Eigen::Index j = 0; j < n; ++j) ad.emplace_back(b[j], Eigen::VectorXd::Unit(n, j));
    r.resize(p_.y.size());
    J.resize(p_.y.size(), n);
    for (Eigen::Index i = 0; i < p_.y.size(); ++i) {
      const Ad v = f_(ad, p_.x[i]);
      r[i] = p_.y[i] - v.value();
      J.row(i) = -v.derivatives().transpose();
    }
    return r.allFinite();
  }

 private:
  const NistProblem& p_;
  Model f_;
};

// log relative error, as in Ceres' NIST example: -log10(|a - c| / |c|), capped at 15.
double lre(double a, double c) {
  if (a == c) return 15.0;
  return std::min(15.0, -std::log10(std::abs(a - c) / std::abs(c)));
}

struct Case {
  const char* name;
  Model f;
};

// A solve with no bounds (Ipopt's "none" is beyond 1e19).
LeastSquaresSummary solve_unbounded(const LeastSquaresProblem& problem,
                                    const Eigen::VectorXd& start,
                                    const LeastSquaresOptions& o = {}) {
  const Eigen::Index n = start.size();
  return solve_least_squares(problem, start, Eigen::VectorXd::Constant(n, -1e20),
                             Eigen::VectorXd::Constant(n, 1e20), o);
}

// What a start is held to: the certified answer; or, for the two hard starts a local solver misses
// (Eckerle4 and MGH09 from start 1), what it does instead, stated in doc/identification.md: it
// converges to another stationary point, with a higher RSS (and standard errors that say the
// point is flat).
enum class Expect { kCertified, kOtherStationaryPoint };

void check_nist(const Case& c, Expect first = Expect::kCertified,
                Expect second = Expect::kCertified) {
  const NistProblem p = read_nist(c.name);
  const NistRegression problem(p, c.f);
  for (int start = 0; start < 2; ++start) {
    const Expect e = start == 0 ? first : second;
    LeastSquaresOptions o;
    o.tolerance = 1e-14;
    o.max_iterations = 500;
    const LeastSquaresSummary s = solve_unbounded(problem, p.starts.row(start).transpose(), o);
    double worst = 15.0;
    for (Eigen::Index j = 0; j < p.certified.size(); ++j) {
      worst = std::min(worst, lre(s.parameters[j], p.certified[j]));
      worst = std::min(worst, lre(s.standard_errors[j], p.certified_sd[j]));
    }
    worst = std::min(worst, lre(2.0 * s.final_cost, p.certified_rss));
    std::printf("%-9s start %d: %s; RSS %.10g (certified %.10g); min LRE %.1f\n", c.name, start + 1,
                s.message.c_str(), 2.0 * s.final_cost, p.certified_rss, worst);
    switch (e) {
      case Expect::kCertified:
        EXPECT_TRUE(s.converged()) << c.name << " start " << start + 1 << ": " << s.message;
        EXPECT_GE(worst, 4.0) << c.name << " start " << start + 1;
        break;
      case Expect::kOtherStationaryPoint:
        EXPECT_GT(2.0 * s.final_cost, 1.01 * p.certified_rss) << c.name << " start " << start + 1;
        EXPECT_GT(s.standard_errors.maxCoeff(), 1e3 * p.certified.cwiseAbs().maxCoeff());  // flat
        break;
    }
  }
}

using std::exp;
using std::pow;

TEST(NistStrd, Misra1a) {
  check_nist({"Misra1a", [](const std::vector<Ad>& b, double x) -> Ad {
                return b[0] * (1.0 - exp(-b[1] * x));
              }});
}
TEST(NistStrd, Chwirut2) {
  check_nist({"Chwirut2", [](const std::vector<Ad>& b, double x) -> Ad {
                return exp(-b[0] * x) / (b[1] + b[2] * x);
              }});
}
TEST(NistStrd, DanWood) {
  check_nist({"DanWood", [](const std::vector<Ad>& b, double x) -> Ad {
                return b[0] * exp(b[1] * std::log(x));
              }});
}
TEST(NistStrd, Kirby2) {
  check_nist({"Kirby2", [](const std::vector<Ad>& b, double x) -> Ad {
                return (b[0] + b[1] * x + b[2] * x * x) / (1.0 + b[3] * x + b[4] * x * x);
              }});
}
TEST(NistStrd, Thurber) {
  check_nist({"Thurber", [](const std::vector<Ad>& b, double x) -> Ad {
                return (b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x) /
                       (1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x);
              }});
}
TEST(NistStrd, MGH09) {
  check_nist({"MGH09",
              [](const std::vector<Ad>& b, double x) -> Ad {
                return b[0] * (x * x + x * b[1]) / (x * x + x * b[2] + b[3]);
              }},
             Expect::kOtherStationaryPoint, Expect::kCertified);
}
TEST(NistStrd, Eckerle4) {
  check_nist({"Eckerle4",
              [](const std::vector<Ad>& b, double x) -> Ad {
                const Ad u = (x - b[2]) / b[1];
                return (b[0] / b[1]) * exp(-0.5 * u * u);
              }},
             Expect::kOtherStationaryPoint, Expect::kCertified);
}
TEST(NistStrd, BoxBOD) {
  check_nist({"BoxBOD", [](const std::vector<Ad>& b, double x) -> Ad {
                return b[0] * (1.0 - exp(-b[1] * x));
              }});
}

}  // namespace
}  // namespace emadiag

namespace emadiag {
namespace {

// A fit whose model cannot be evaluated beyond p = 2 while the data pull towards 3.
class BrokenBeyondTwo : public LeastSquaresProblem {
 public:
  int parameter_count() const override { return 1; }
  int residual_count() const override { return 3; }
  bool residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override {
    if (p[0] > 2.0) return false;
    r.resize(3);
    r << p[0] - 3.0, 0.5 * (p[0] - 3.0), 0.1;
    return true;
  }
};

TEST(LeastSquaresFailures, IterationLimitEndsWithTheBestPointAndSaysSo) {
  const NistProblem p = read_nist("Misra1a");
  const NistRegression problem(
      p, [](const std::vector<Ad>& b, double x) -> Ad { return b[0] * (1.0 - exp(-b[1] * x)); });
  LeastSquaresOptions o;
  o.max_iterations = 2;
  const LeastSquaresSummary s = solve_unbounded(problem, p.starts.row(0).transpose(), o);
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(to_string(s.status), "iteration_limit");
  EXPECT_TRUE(s.is_usable());  // the best point so far is an estimate, though not converged
  EXPECT_NE(s.message.find("iteration limit"), std::string::npos) << s.message;
  EXPECT_LE(s.final_cost, s.initial_cost);
  EXPECT_EQ(s.parameters.size(), 2);
}

TEST(LeastSquaresFailures, NonFiniteModelNeverCrashes) {
  const BrokenBeyondTwo problem;
  const LeastSquaresSummary s =
      solve_least_squares(problem, Eigen::VectorXd::Constant(1, 0.0),
                          Eigen::VectorXd::Constant(1, -10.0), Eigen::VectorXd::Constant(1, 10.0));
  std::printf("broken model: %s, best p = %.6f\n", s.message.c_str(), s.parameters[0]);
  EXPECT_FALSE(s.message.empty());
  EXPECT_LE(s.parameters[0], 2.0);  // the best point is one the model could evaluate
  EXPECT_LT(s.final_cost, s.initial_cost);
  const LeastSquaresSummary bad_start =
      solve_least_squares(problem, Eigen::VectorXd::Constant(1, 5.0),
                          Eigen::VectorXd::Constant(1, -10.0), Eigen::VectorXd::Constant(1, 10.0));
  EXPECT_FALSE(bad_start.converged());
  EXPECT_EQ(bad_start.status, SolverStatus::invalid_start) << to_string(bad_start.status);
  EXPECT_FALSE(bad_start.is_usable());
  EXPECT_NE(bad_start.message.find("non-finite"), std::string::npos) << bad_start.message;
}

// Counts the passes Ipopt's requests turn into, and the points they are at.
class CountingProblem : public LeastSquaresProblem {
 public:
  explicit CountingProblem(const LeastSquaresProblem& p) : p_(p) {}
  int parameter_count() const override { return p_.parameter_count(); }
  int residual_count() const override { return p_.residual_count(); }
  bool residuals(const Eigen::VectorXd& b, Eigen::VectorXd& r) const override {
    ++residual_passes;
    return p_.residuals(b, r);
  }
  bool jacobian(const Eigen::VectorXd& b, Eigen::VectorXd& r, Eigen::MatrixXd& J) const override {
    jacobian_points.push_back(b);
    return p_.jacobian(b, r, J);
  }
  mutable int residual_passes = 0;
  mutable std::vector<Eigen::VectorXd> jacobian_points;

 private:
  const LeastSquaresProblem& p_;
};

// The NLP's cache: Ipopt asks twice for the gradient at the start, with new_x set both times,
// and for cost and gradient at every accepted point; each of these is one pass, never two in a
// row at one point. The summary's counts are the problem's passes (less the one Jacobian for
// the uncertainty when the best point is not the last one evaluated).
TEST(LeastSquaresEvaluations, NoPassIsRepeatedAtOnePointAndTheSummaryCountsThem) {
  const NistProblem p = read_nist("Misra1a");
  const NistRegression misra(
      p, [](const std::vector<Ad>& b, double x) -> Ad { return b[0] * (1.0 - exp(-b[1] * x)); });
  for (int start = 0; start < 2; ++start) {
    const CountingProblem counted(misra);
    const LeastSquaresSummary s = solve_unbounded(counted, p.starts.row(start).transpose());
    const int jacobians = static_cast<int>(counted.jacobian_points.size());
    std::printf("Misra1a start %d: %d iterations, %d residual and %d Jacobian passes\n", start + 1,
                s.iterations, counted.residual_passes, jacobians);
    ASSERT_TRUE(s.converged()) << s.message;
    EXPECT_EQ(s.cost_evaluations, counted.residual_passes);
    EXPECT_GE(jacobians, s.jacobian_evaluations);
    EXPECT_LE(jacobians, s.jacobian_evaluations + 1);
    for (std::size_t a = 1; a < counted.jacobian_points.size(); ++a)
      EXPECT_NE(counted.jacobian_points[a], counted.jacobian_points[a - 1]) << "pass " << a;
  }
}

// The step test stops where the next Gauss-Newton step is below the tolerance in standard
// errors; the certified optimum must then be that close (Misra1a and Thurber, both starts; Ipopt's
// own tolerance is set out of reach, so only the step test can stop them).
TEST(LeastSquaresStepStop, StopsWithinTheToleranceInStandardErrorsOfTheCertifiedOptimum) {
  const NistProblem misra = read_nist("Misra1a"), thurber = read_nist("Thurber");
  const NistRegression problems[] = {
      {misra,
       [](const std::vector<Ad>& b, double x) -> Ad { return b[0] * (1.0 - exp(-b[1] * x)); }},
      {thurber, [](const std::vector<Ad>& b, double x) -> Ad {
         return (b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x) /
                (1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x);
       }}};
  const NistProblem* data[] = {&misra, &thurber};
  constexpr double kTolerance = 1e-3;
  for (int k = 0; k < 2; ++k) {
    for (int start = 0; start < 2; ++start) {
      LeastSquaresOptions o;
      o.tolerance = 1e-30;
      o.max_iterations = 500;
      o.standard_error_tolerance = kTolerance;
      const LeastSquaresSummary s =
          solve_unbounded(problems[k], data[k]->starts.row(start).transpose(), o);
      ASSERT_TRUE(s.converged()) << s.message;
      EXPECT_GE(s.step_standard_errors, 0.0) << s.message;
      EXPECT_LE(s.step_standard_errors, kTolerance);
      EXPECT_NE(s.message.find("standard errors"), std::string::npos) << s.message;
      // The step is the previous iterate's Hessian's: 2x the tolerance leaves it its slack.
      const Eigen::VectorXd z =
          (s.parameters - data[k]->certified).cwiseQuotient(data[k]->certified_sd);
      std::printf("%s start %d: %d iterations, step %.2g se, max |p - certified| %.2g se\n",
                  k == 0 ? "Misra1a" : "Thurber", start + 1, s.iterations, s.step_standard_errors,
                  z.cwiseAbs().maxCoeff());
      EXPECT_LE(z.cwiseAbs().maxCoeff(), 2.0 * kTolerance) << k << " start " << start + 1;
    }
  }
  // Off (the default): Ipopt's tests alone, and the Summary says the step test did not stop it.
  const LeastSquaresSummary s = solve_unbounded(problems[0], misra.starts.row(0).transpose());
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.step_standard_errors, -1.0);
}

// A cost term through the solver: a straight line plus the ridge term g = lambda/2 |p - p0|^2
// (Hessian lambda I). Its minimum is exact: (A'A + lambda I) p = A'y + lambda p0.
class RidgeLine : public LeastSquaresProblem {
 public:
  int parameter_count() const override { return 2; }
  int residual_count() const override { return 40; }
  bool residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override {
    r = A() * p - y();
    return true;
  }
  bool jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) const override {
    residuals(p, r);
    J = A();
    return true;
  }
  double cost_term(const Eigen::VectorXd& p, Eigen::VectorXd* gradient,
                   Eigen::MatrixXd* hessian) const override {
    if (gradient) *gradient = kLambda * (p - p0());
    if (hessian) *hessian = kLambda * Eigen::MatrixXd::Identity(2, 2);
    return 0.5 * kLambda * (p - p0()).squaredNorm();
  }
  static Eigen::MatrixXd A() {
    Eigen::MatrixXd a(40, 2);
    for (int i = 0; i < 40; ++i) a(i, 0) = 1.0, a(i, 1) = 0.1 * i;
    return a;
  }
  static Eigen::VectorXd y() {
    Eigen::VectorXd v(40);
    for (int i = 0; i < 40; ++i) v[i] = 1.0 + 2.0 * 0.1 * i + 0.05 * std::sin(3.0 * i);
    return v;
  }
  static Eigen::VectorXd p0() { return (Eigen::VectorXd(2) << 5.0, -1.0).finished(); }
  static constexpr double kLambda = 30.0;
};

TEST(LeastSquaresCostTerm, TheSolverMinimizesTheResidualsPlusTheTerm) {
  const RidgeLine problem;
  const LeastSquaresSummary s = solve_unbounded(problem, Eigen::VectorXd::Zero(2));
  ASSERT_TRUE(s.converged()) << s.message;
  const Eigen::MatrixXd A = RidgeLine::A();
  const Eigen::VectorXd exact =
      (A.transpose() * A + RidgeLine::kLambda * Eigen::MatrixXd::Identity(2, 2))
          .lu()
          .solve(A.transpose() * RidgeLine::y() + RidgeLine::kLambda * RidgeLine::p0());
  const Eigen::VectorXd plain = A.colPivHouseholderQr().solve(RidgeLine::y());
  std::printf("ridge line: %.9f %.9f (exact %.9f %.9f; without the term %.4f %.4f)\n",
              s.parameters[0], s.parameters[1], exact[0], exact[1], plain[0], plain[1]);
  EXPECT_NEAR(s.parameters[0], exact[0], 1e-8);
  EXPECT_NEAR(s.parameters[1], exact[1], 1e-8);
  EXPECT_GT((exact - plain).norm(), 0.1);  // the term moves the optimum
  const double f = 0.5 * (A * exact - RidgeLine::y()).squaredNorm() +
                   0.5 * RidgeLine::kLambda * (exact - RidgeLine::p0()).squaredNorm();
  EXPECT_NEAR(s.final_cost, f, 1e-9 * f);
  EXPECT_LE(problem.finite_difference_cost_term_gradient(exact).cwiseAbs().maxCoeff() -
                (RidgeLine::kLambda * (exact - RidgeLine::p0())).cwiseAbs().maxCoeff(),
            1e-6);
  // The ridge estimator's covariance is s^2 (A'A + lambda I)^-1 A'A (A'A + lambda I)^-1 (the
  // term is a constant: the estimate's noise is A'y's alone); s^2 (A'A)^-1 is plain least
  // squares', reported beside it.
  const double s2 = (A * s.parameters - RidgeLine::y()).squaredNorm() / (40 - 2);
  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::MatrixXd inv =
      (AtA + RidgeLine::kLambda * Eigen::MatrixXd::Identity(2, 2)).inverse();
  const Eigen::VectorXd sandwich = (s2 * inv * AtA * inv).diagonal().cwiseSqrt();
  const Eigen::VectorXd without = (s2 * AtA.inverse()).diagonal().cwiseSqrt();
  ASSERT_EQ(s.standard_errors_without_term.size(), 2);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(s.standard_errors[j], sandwich[j], 1e-9 * sandwich[j]) << j;
    EXPECT_NEAR(s.standard_errors_without_term[j], without[j], 1e-9 * without[j]) << j;
  }
  EXPECT_LT(s.standard_errors[1], 0.9 * without[1]);  // the ridge shrinks the slope's noise
}

TEST(NormalMatrix, TallGramEqualsTheDenseProduct) {
  // Rows not a multiple of the kernel's 2048-row blocks; a block with an outer stride; a subset
  // of columns added onto a matrix that is not zero.
  Eigen::MatrixXd A(5000, 7);
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    for (Eigen::Index j = 0; j < A.cols(); ++j)
      A(i, j) = std::sin(0.37 * static_cast<double>(i) + 1.3 * static_cast<double>(j)) + 0.1 * j;
  const Eigen::MatrixXd dense = A.transpose() * A;
  EXPECT_LT((tall_gram(A) - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd B = A.block(100, 2, 4321, 3);
  const Eigen::MatrixXd dense_b = B.transpose() * B;
  EXPECT_LT((tall_gram(A.block(100, 2, 4321, 3)) - dense_b).cwiseAbs().maxCoeff(),
            1e-12 * dense_b.cwiseAbs().maxCoeff());
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(7, 7);
  const std::vector<int> columns{1, 4, 6};
  add_tall_gram(A.middleRows(10, 3000), columns, H);
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) {
      const bool listed = std::count(columns.begin(), columns.end(), a) > 0 &&
                          std::count(columns.begin(), columns.end(), b) > 0;
      const double expected =
          (a == b ? 1.0 : 0.0) +
          (listed ? A.col(a).segment(10, 3000).dot(A.col(b).segment(10, 3000)) : 0.0);
      EXPECT_NEAR(H(a, b), expected, 1e-12 * std::max(1.0, std::abs(expected))) << a << ", " << b;
    }
}

TEST(RowInfluence, TheShiftOfALinearFitIsTheRefitWithoutThoseRows) {
  // y = 2 + 3 x on x in [0, 1) with a small deterministic scatter, and two far points (x = 5, 6)
  // that pull the line: they are the most influential rows for both parameters, and for a linear
  // fit the shift is exact.
  const int m = 200;
  Eigen::MatrixXd J(m, 2);
  Eigen::VectorXd y(m);
  for (int i = 0; i < m; ++i) {
    const double x = i < m - 2 ? i / static_cast<double>(m - 2) : 5.0 + (i - (m - 2));
    J(i, 0) = 1.0, J(i, 1) = x;
    y[i] = 2.0 + 3.0 * x + 0.01 * std::sin(7.0 * i) + (i >= m - 2 ? 4.0 : 0.0);
  }
  const Eigen::VectorXd p = J.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd r = J * p - y;  // model - measured, as LeastSquaresProblem's r
  const FewRowsInfluence influence = influence_of_few_rows(J, r, tall_gram(J), 2);
  const Eigen::VectorXd without = J.topRows(m - 2).colPivHouseholderQr().solve(y.head(m - 2));
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(influence.first[static_cast<std::size_t>(j)], m - 2);
    EXPECT_NEAR(influence.shift[j], without[j] - p[j], 1e-9 * std::abs(without[j] - p[j])) << j;
  }
  // A parameter the remaining rows cannot determine: the slope from the far points alone.
  Eigen::MatrixXd K = J;
  K.col(1).head(m - 2).setZero();
  const Eigen::VectorXd q = K.colPivHouseholderQr().solve(y);
  const FewRowsInfluence alone = influence_of_few_rows(K, K * q - y, tall_gram(K), 2);
  EXPECT_TRUE(std::isnan(alone.shift[1]));
}

// Only a + b and c enter: the pair is undetermined, c is not, and its standard error is that of
// the linear fit in (a + b, c). (Coupled rows, so that the eigensolver leaves round-off on c in
// the undetermined direction.)
class UndeterminedPair : public LeastSquaresProblem {
 public:
  int parameter_count() const override { return 3; }
  int residual_count() const override { return 100; }
  bool residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const override {
    r.resize(100);
    for (int i = 0; i < 50; ++i) r[i] = p[0] + p[1] - (3.0 + 0.1 * std::sin(1.0 + i));
    for (int i = 0; i < 50; ++i)
      r[50 + i] = p[2] * x(i) + 0.3 * (p[0] + p[1]) - (2.0 * x(i) + 1.0 + 0.1 * std::cos(3.0 * i));
    return true;
  }
  bool jacobian(const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) const override {
    residuals(p, r);
    J = Eigen::MatrixXd::Zero(100, 3);
    J.block(0, 0, 50, 2).setOnes();
    for (int i = 0; i < 50; ++i) J(50 + i, 0) = J(50 + i, 1) = 0.3, J(50 + i, 2) = x(i);
    return true;
  }
  static double x(int i) { return 0.5 + 0.03 * i; }
};

TEST(LeastSquaresUncertainty, AnUndeterminedPairLeavesTheOtherStandardErrorsAlone) {
  const UndeterminedPair problem;
  const LeastSquaresSummary s = solve_unbounded(problem, Eigen::VectorXd::Ones(3));
  ASSERT_TRUE(s.converged()) << s.message;
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(100, 2);  // columns a + b, c
  X.col(0).head(50).setOnes();
  for (int i = 0; i < 50; ++i) X(50 + i, 0) = 0.3, X(50 + i, 1) = UndeterminedPair::x(i);
  const double s2 = 2.0 * s.final_cost / (100 - 3);
  const double se_c = std::sqrt(s2 * (X.transpose() * X).inverse()(1, 1));
  EXPECT_NEAR(s.standard_errors[2], se_c, 1e-6 * se_c);
  EXPECT_GT(s.standard_errors[0], 1e100);
  EXPECT_GT(s.standard_errors[1], 1e100);
  EXPECT_NEAR(std::abs(s.correlation(0, 1)), 1.0, 1e-9);
}

TEST(LeastSquaresFailures, InfeasibleBoundsAreReported) {
  const BrokenBeyondTwo problem;
  const LeastSquaresSummary s =
      solve_least_squares(problem, Eigen::VectorXd::Constant(1, 0.0),
                          Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(s.status, SolverStatus::infeasible_bounds);
  EXPECT_FALSE(s.is_usable());
  EXPECT_NE(s.message.find("lower bound 1 above its upper bound -1"), std::string::npos)
      << s.message;
}

}  // namespace
}  // namespace emadiag

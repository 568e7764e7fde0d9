#include "estimation/ema_identification.h"

#include "estimation/fit_usability.h"
#include "estimation/model_fit.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <type_traits>

#include "estimation/kinematic_parity.h"
#include "estimation/row_influence.h"
#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/determined_inverse.h"
#include "lib/numerics/noise_sigma.h"
#include "lib/numerics/runge_kutta.h"
#include "lib/numerics/tall_gram.h"

namespace emadiag {
namespace {

struct Series {
  std::vector<double> w, x, i, f, tw, tn;
  double h = 0;
  bool has_x = false, has_thermal = false;
  double sigma_i = 0, sigma_f = 0;  // the inputs' noise (noise_sigma), used by weights and checks
};

// Whether the recordings must hold the load: not when the model estimates it (unmeasured_load).
enum class LoadChannel { kRequired, kOptional };
LoadChannel load_channel_for(const EmaModel& model) {
  return model.models_the_load() ? LoadChannel::kOptional : LoadChannel::kRequired;
}

// The catalog's effects that estimate the load, for the message that offers them.
std::string effects_that_model_the_load() {
  std::vector<std::string_view> names;
  for (const Effect* e : effects_catalog())
    if (e->traits().models_the_load) names.push_back(e->name());
  return fmt::format("{}", fmt::join(names, " or "));
}

Series series_of(const Recording& rec, std::size_t index, LoadChannel load) {
  const RateGroup* g = rec.group_of("velocity");
  for (const char* c : {"velocity", "current"})
    if (!g || !g->has(c))
      throw InputError(fmt::format(
          "recording {}: identification needs channel '{}' (with velocity, current, load "
          "in one rate group)",
          index + 1, c));
  if (!g->has("load") && load == LoadChannel::kRequired)
    throw InputError(fmt::format(
        "recording {}: identification needs channel 'load' (with velocity and current in one "
        "rate group). Without a load cell give the load as a constant (`# load_N: VALUE` in the "
        "recording, or `emadiag import --constant`), or estimate it with the model: identify "
        "--add {} (doc/your-data.md)",
        index + 1, effects_that_model_the_load()));
  Series s;
  s.h = 1.0 / g->sample_rate_hz();
  s.w = g->channel("velocity").samples;
  s.i = g->channel("current").samples;
  s.f = g->has("load") ? g->channel("load").samples : std::vector<double>(s.w.size(), 0.0);
  s.sigma_i = sensor_noise(s.i).sigma;
  s.sigma_f = sensor_noise(s.f).sigma;
  if (has_rod_position(rec)) s.x = g->channel("position").samples, s.has_x = true;
  if (has_temperatures(rec)) {
    s.tw = g->channel("temp_motor").samples;
    s.tn = g->channel("temp_nut").samples;
    s.has_thermal = true;
  }
  return s;
}

// Where each recording's inputs and measured states are largest, for the error when the model
// overflows on them: a corrupt value (a stray exponent) shows there as a far outlier.
std::string largest_values(const std::vector<Series>& data) {
  std::string text;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Series& s = data[k];
    const std::pair<const char*, const std::vector<double>*> channels[] = {
        {"current [A]", &s.i},
        {"load [N]", &s.f},
        {"velocity [rad/s]", &s.w},
        {"position [m]", &s.x}};
    for (const auto& [name, v] : channels) {
      const auto it = std::max_element(
          v->begin(), v->end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
      if (it == v->end()) continue;
      const double t = s.h * static_cast<double>(it - v->begin());
      text += fmt::format("{}recording {}: |{}| {:.3g} at {:.4f} s", text.empty() ? "" : "; ",
                          k + 1, name, std::abs(*it), t);
    }
  }
  return text;
}

// A measured sample so far from the model (a corrupt value: a stray exponent) that its weighted
// residual's square overflows the cost; the first such row, by channel and time.
void throw_if_a_residual_overflows(const Eigen::VectorXd& r, const std::vector<ResidualRow>& rows) {
  EMADIAG_CHECK(rows.size() == static_cast<std::size_t>(r.size()), "one row per residual");
  for (Eigen::Index k = 0; k < r.size(); ++k)
    if (std::isfinite(r[k]) && !std::isfinite(r[k] * r[k])) {
      const ResidualRow& row = rows[static_cast<std::size_t>(k)];
      throw InputError(fmt::format(
          "recording {}, {} near {:.4f} s: the measurement is {:.3g} noise sigmas from the model's "
          "prediction, beyond any misfit (a corrupt value?): check the recording there",
          row.recording + 1, row.channel, row.time_s, std::abs(r[k])));
    }
}

// The model overflowed on these recordings' inputs (a solver's start, or a fit's evaluation).
[[noreturn]] void throw_non_finite_prediction(const std::vector<Series>& data) {
  throw InputError(fmt::format(
      "the model's prediction on this recording is not finite (an overflow): check the inputs "
      "for corrupt values; their largest magnitudes, from the recording's start: {}",
      largest_values(data)));
}

// Samples per thermal block (the thermal model's step and its averaging window).
std::size_t thermal_block_length(const Series& s, double thermal_step_s) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(thermal_step_s / s.h)));
}

// The inputs of one RK4 step from sample k: at its start, its middle and its end. Mid-step inputs
// by cubic (Catmull-Rom) interpolation: the current moves within a sample (1 kHz loop) and a
// straight line between samples would bias the inertia.
template <class In>
struct StepInputs {
  In i0, im, i1, f0, fm, f1;
};

StepInputs<double> step_inputs(const Series& s, std::size_t k) {
  const std::size_t km = k > 0 ? k - 1 : k, kp = std::min(k + 2, s.i.size() - 1);
  const auto mid = [&](const std::vector<double>& y) {
    return (-y[km] + 9.0 * y[k] + 9.0 * y[k + 1] - y[kp]) / 16.0;
  };
  return {s.i[k], mid(s.i), s.i[k + 1], s.f[k], mid(s.f), s.f[k + 1]};
}

// y[k], y[k + 2], y[k + 4], y[k + 6]: a sample of four consecutive one-step segments side by
// side, loaded as one vector. (Lanes written one by one and read back whole stall the CPU's store
// forwarding: the plain pass took 10 % longer so.)
Lanes every_other(const std::vector<double>& y, std::size_t k) {
  return Eigen::Map<const Lanes, Eigen::Unaligned, Eigen::InnerStride<2>>(y.data() + k);
}

// The inputs of four one-step segments side by side, from samples k, k + 2, k + 4, k + 6: as
// step_inputs(s, k) lane by lane, where the interpolation reaches past the record's ends.
StepInputs<Lanes> step_inputs_every_other(const Series& s, std::size_t k) {
  if (k == 0 || k + 8 >= s.i.size()) {
    StepInputs<Lanes> u;
    for (int l = 0; l < 4; ++l) {
      const StepInputs<double> a = step_inputs(s, k + 2 * static_cast<std::size_t>(l));
      u.i0[l] = a.i0, u.im[l] = a.im, u.i1[l] = a.i1, u.f0[l] = a.f0, u.fm[l] = a.fm,
      u.f1[l] = a.f1;
    }
    return u;
  }
  const auto mid = [&](const std::vector<double>& y) -> Lanes {
    return (-every_other(y, k - 1) + 9.0 * every_other(y, k) + 9.0 * every_other(y, k + 1) -
            every_other(y, k + 2)) /
           16.0;
  };
  return {every_other(s.i, k), mid(s.i), every_other(s.i, k + 1),
          every_other(s.f, k), mid(s.f), every_other(s.f, k + 1)};
}

std::vector<int> all_columns(int n) {
  std::vector<int> c(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) c[static_cast<std::size_t>(j)] = j;
  return c;
}

// Two states stepped together by rk4_step (lib/numerics/runge_kutta.h): the winding and nut
// temperatures.
template <class S>
struct StatePair {
  S first, second;
};
template <class S>
StatePair<S> operator+(const StatePair<S>& x, const StatePair<S>& y) {
  return {x.first + y.first, x.second + y.second};
}
template <class S>
StatePair<S> operator*(double c, const StatePair<S>& x) {
  return {c * x.first, c * x.second};
}

// Residual rows, built by one pass templated on the scalar: double when nothing is differentiated,
// Dual for Jacobians and for the projected segments' nuisance directions.
class EmaOutputError : public LeastSquaresProblem {
 public:
  // The one-step rows' weights from weights_from's K_t and J (default: model's).
  EmaOutputError(const EmaModel& model, std::vector<Series> data, std::vector<int> free,
                 const IdentificationOptions& o, const EmaModel* weights_from = nullptr)
      : model_(model),
        effects_free_(model.effect_names().empty()),
        data_(std::move(data)),
        free_(std::move(free)),
        options_(o) {
    for (const Series& s : data_) {
      // One-step prediction from a measured speed carries that speed's noise too, and the current's
      // noise integrated over the step: sigma_e^2 = 2 sigma_w^2 + (h K_t sigma_i / J)^2 at the
      // start model (fixed weights: parameter-dependent ones would bias a plain least-squares fit).
      const EmaModel& w = weights_from ? *weights_from : model;
      const double kt = w.parameter("torque_constant_Nm_A"), J = w.parameter("inertia_kg_m2");
      const double sw = sensor_noise(s.w).sigma, si = s.sigma_i;
      const bool one_step = segment_length(s) == 2;
      sigma_w_.push_back(one_step ? std::sqrt(2.0 * sw * sw + std::pow(s.h * kt * si / J, 2)) : sw);
      sigma_x_.push_back(s.has_x ? (one_step ? std::sqrt(2.0) : 1.0) * sensor_noise(s.x).sigma
                                 : 1.0);
      sigma_tw_.push_back(s.has_thermal ? sensor_noise(s.tw).sigma : 1.0);
      sigma_tn_.push_back(s.has_thermal ? sensor_noise(s.tn).sigma : 1.0);
      blocks_.push_back(s.has_thermal ? thermal_blocks(s) : ThermalBlocks{});
    }
    lay_out_rows();
    // The mechanics never read the thermal-only parameters (nor the initial temperatures): their
    // Jacobian columns are zero in the mechanical rows, which are therefore differentiated in the
    // other free parameters only (8 directions instead of 16 for the base model).
    for (std::size_t j = 0; j < free_.size(); ++j)
      if (!model_.parameters().all()[static_cast<std::size_t>(free_[j])].is_thermal())
        mechanical_columns_.push_back(static_cast<int>(j));
  }
  int parameter_count() const override {
    return static_cast<int>(free_.size() + 2 * thermal_count());
  }
  int residual_count() const override { return residual_count_; }
  int active_residual_count() const override {
    return residual_count_ - static_cast<int>(excluded_rows_.size());
  }
  bool residuals(const Eigen::VectorXd& q, Eigen::VectorXd& r) const override {
    if (!evaluate(q, r, nullptr)) return false;
    leave_out(r, nullptr);
    return true;
  }
  bool jacobian(const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd& J) const override {
    if (!evaluate(q, r, &J)) return false;
    leave_out(r, &J);
    return true;
  }
  /// The residuals of every row, the left-out ones too.
  bool residuals_of_every_row(const Eigen::VectorXd& q, Eigen::VectorXd& r) const {
    return evaluate(q, r, nullptr);
  }
  double cost_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                   Eigen::MatrixXd* hessian) const override;

  /// The one-step rows (speed and position) beyond k robust sigmas of their channel in r (per
  /// recording: sigma = 1.4826 median |r|), in increasing order; of a channel with more than
  /// max_fraction of its rows beyond, only that many, the largest (and capped is set).
  std::vector<int> outlying_rows(const Eigen::VectorXd& r, double k, double max_fraction,
                                 bool& capped) const;
  /// Rows set to zero (residual and Jacobian) from now on, out of the fit; in increasing order.
  void leave_out_rows(std::vector<int> rows) { excluded_rows_ = std::move(rows); }
  const std::vector<int>& left_out_rows() const { return excluded_rows_; }
  // The mechanical rows are zero outside the mechanical columns: their product is taken over
  // those columns alone (5 of 12 for the base model).
  Eigen::MatrixXd normal_matrix(const Eigen::MatrixXd& J) const override;

  std::size_t thermal_count() const {
    return static_cast<std::size_t>(
        std::count_if(data_.begin(), data_.end(), [](const Series& s) { return s.has_thermal; }));
  }
  /// The operating point of every residual row, in row order.
  std::vector<ResidualRow> row_info() const;
  /// Measured and modelled outputs per channel, from the weighted residuals r at a point.
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> predictions(
      const Eigen::VectorXd& r) const;
  /// The weights' sigma per channel present (those of the first recording).
  std::map<std::string, double> channel_sigmas() const {
    std::map<std::string, double> out{{"velocity", sigma_w_[0]}};
    if (data_.front().has_x) out["position"] = sigma_x_[0];
    if (data_.front().has_thermal) out["temp_motor"] = sigma_tw_[0], out["temp_nut"] = sigma_tn_[0];
    return out;
  }

 private:
  // Samples per shooting segment: 2 is one-step-ahead prediction from the measured state.
  std::size_t segment_length(const Series& s) const {
    return std::max<std::size_t>(
        2, static_cast<std::size_t>(std::llround(options_.segment_s / s.h)) + 1);
  }
  // Segments tile the record: one-step segments start at every other sample. (Starting one at
  // every sample doubles the rows but, on the simulator's data, moves the inertia estimate by
  // 2.4 % — a sign that the current's representation between samples limits the inertia; see
  // doc/identification.md, known limits.)
  std::size_t segment_stride(const Series& s) const { return segment_length(s); }
  std::size_t segment_count(const Series& s) const {
    const std::size_t L = segment_length(s);
    return s.w.size() >= L ? (s.w.size() - L) / segment_stride(s) + 1 : 0;
  }
  std::size_t block_length(const Series& s) const {
    return thermal_block_length(s, options_.thermal_step_s);
  }
  // Rows per recording: its mechanical rows, then its thermal rows.
  void lay_out_rows() {
    int rows = 0;
    for (const Series& s : data_) {
      mechanical_row_.push_back(rows);
      rows += static_cast<int>(segment_count(s) * (segment_length(s) - 1) * (s.has_x ? 2 : 1));
      thermal_row_.push_back(rows);
      if (s.has_thermal) rows += static_cast<int>(2 * (s.w.size() / block_length(s)));
    }
    residual_count_ = rows;
  }

  bool evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd* J) const;
  void leave_out(Eigen::VectorXd& r, Eigen::MatrixXd* J) const {
    for (int k : excluded_rows_) {
      r[k] = 0.0;
      if (J) J->row(k).setZero();
    }
  }
  template <class S>
  double input_noise_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                          Eigen::MatrixXd* hessian) const;
  // One recording's sum over its kept speed rows of sigma_i^2 g_i^2 + sigma_F^2 g_F^2, and (S a
  // dual) the sum of the gains' outer products, for input_noise_term.
  template <class S>
  std::pair<S, Eigen::MatrixXd> input_gain_sums(std::size_t s_index, const std::vector<S>& pm,
                                                int n_main) const;
  // Sizes J and zeroes what the passes do not write: the mechanical rows' columns of the
  // parameters the mechanics do not depend on (a 180 000 x 12 Jacobian is 17 MB).
  void zero_unwritten_jacobian(Eigen::MatrixXd& J) const {
    J.resize(residual_count_, parameter_count());
    std::vector<bool> written(static_cast<std::size_t>(parameter_count()), false);
    for (int c : mechanical_columns_) written[static_cast<std::size_t>(c)] = true;
    for (std::size_t s = 0; s < data_.size(); ++s)
      for (int c = 0; c < parameter_count(); ++c)
        if (!written[static_cast<std::size_t>(c)])
          J.col(c).segment(mechanical_row_[s], thermal_row_[s] - mechanical_row_[s]).setZero();
  }
  template <class S>
  bool mechanical_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd* J,
                       bool projected) const;
  template <class S>
  void thermal_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r, Eigen::MatrixXd* J) const;
  // One RK4 step of the shaft (theta, omega) under inputs u.
  template <class S, class In>
  void shaft_step(const std::vector<S>& pm, double ta, const StepInputs<In>& u, double h, S& theta,
                  S& omega) const;
  // The mechanical rows of recording s_index from its segment first_segment on.
  template <class S>
  bool mechanical_rows(const Series& s, std::size_t s_index, const std::vector<S>& pm, double ta,
                       int n_main, int nd_mech, bool projected, std::size_t first_segment,
                       Eigen::VectorXd& r, Eigen::MatrixXd* J) const;
  // Four-lane evaluation serves the base model (effects branch on values) with up to 8 directions.
  bool in_lanes(int directions) const { return model_.effects().empty() && directions <= 8; }
  // One-step rows four segments at a time, N directions (the mechanical columns, or none): the
  // base model only. Sets done to the segments computed (a multiple of 4).
  template <int N>
  bool mechanical_rows_in_lanes(const Series& s, std::size_t s_index, const Eigen::VectorXd& q,
                                Eigen::VectorXd& r, Eigen::MatrixXd* J, std::size_t& done) const;
  // Mean heat into the nut per thermal block [W] (screw and friction losses at the measured speed
  // and load) and, with_jacobian, its derivatives in the free parameters (blocks x parameters).
  template <class M>
  void block_heats(const Series& s, const Eigen::VectorXd& q, bool with_jacobian,
                   Eigen::VectorXd& heat, Eigen::MatrixXd& derivatives) const;
  template <class S>
  void thermal_rows(const Series& s, std::size_t s_index, const Eigen::VectorXd& q,
                    const std::vector<S>& pt, int nd, S tw, S tn, Eigen::VectorXd& r,
                    Eigen::MatrixXd* J) const;

  const EmaModel& model_;
  bool effects_free_;  // the base model: its input gains depend on the state only by power flow
  std::vector<Series> data_;
  std::vector<int> free_;  // indices into the model's parameter vector
  const IdentificationOptions& options_;
  std::vector<double> sigma_w_, sigma_x_, sigma_tw_, sigma_tn_;
  // Per thermal block of each recording: the current's rms and the mean temperature readings.
  struct ThermalBlocks {
    std::vector<double> i_rms, tw, tn;
  };
  ThermalBlocks thermal_blocks(const Series& s) const {
    ThermalBlocks t;
    const std::size_t B = block_length(s);
    for (std::size_t b = 0; b < s.w.size() / B; ++b) {
      double i2 = 0.0, tw = 0.0, tn = 0.0;
      for (std::size_t k = b * B; k < (b + 1) * B; ++k)
        i2 += s.i[k] * s.i[k], tw += s.tw[k], tn += s.tn[k];
      t.i_rms.push_back(std::sqrt(i2 / static_cast<double>(B)));
      t.tw.push_back(tw / static_cast<double>(B));
      t.tn.push_back(tn / static_cast<double>(B));
    }
    return t;
  }
  std::vector<ThermalBlocks> blocks_;
  std::vector<int> mechanical_row_, thermal_row_;  // first row of each recording's blocks
  std::vector<int> mechanical_columns_;            // the free parameters the mechanics depend on
  int residual_count_ = 0;
  std::vector<int> excluded_rows_;  // left out of the fit (outlying one-step rows), increasing
};

Eigen::MatrixXd EmaOutputError::normal_matrix(const Eigen::MatrixXd& J) const {
  const std::vector<int> all = all_columns(static_cast<int>(J.cols()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(J.cols(), J.cols());
  for (std::size_t s = 0; s < data_.size(); ++s) {
    const Eigen::Index r0 = mechanical_row_[s], t0 = thermal_row_[s];
    const Eigen::Index t1 = s + 1 < data_.size() ? mechanical_row_[s + 1] : J.rows();
    add_tall_gram(J.middleRows(r0, t0 - r0), mechanical_columns_, H);
    add_tall_gram(J.middleRows(t0, t1 - t0), all, H);
  }
  return H;
}

// A scalar of the pass: double where nothing is differentiated, a Dual with nd zero directions
// (a fixed-width Dual has all its N).
template <class S>
S constant(double v, int nd) {
  if constexpr (std::is_same_v<S, double> || kIsLaneDual<S>) {
    return S(v);
  } else {
    using D = typename S::DerType;
    if constexpr (D::SizeAtCompileTime == Eigen::Dynamic)
      return S(v, D::Zero(nd));
    else
      return S(v, D::Zero());
  }
}

// Model parameter vector as scalars, the free ones at q; free parameter columns[d] seeded with
// direction d.
template <class S>
std::vector<S> pass_parameters(const EmaModel& m, const Eigen::VectorXd& q,
                               const std::vector<int>& free, int nd,
                               const std::vector<int>& columns) {
  std::vector<double> values = m.parameters().values();
  for (std::size_t j = 0; j < free.size(); ++j)
    values[static_cast<std::size_t>(free[j])] = q[static_cast<Eigen::Index>(j)];
  std::vector<S> p;
  for (double v : values) p.push_back(constant<S>(v, nd));
  if constexpr (kIsLaneDual<S>)
    EMADIAG_CHECK(columns.size() <= static_cast<std::size_t>(S::kDirections),
                  "one lane direction per seeded parameter");
  for (std::size_t d = 0; d < columns.size(); ++d) {
    S& x = p[static_cast<std::size_t>(free[static_cast<std::size_t>(columns[d])])];
    if constexpr (kIsLaneDual<S>) {
      if constexpr (S::kDirections > 0) x.d[d] = Lanes::Ones();
    } else if constexpr (!std::is_same_v<S, double>) {
      x.derivatives()[static_cast<Eigen::Index>(d)] = 1.0;
    }
  }
  return p;
}

// Calls pass(S{}) with the cheapest scalar that carries `width` derivative directions.
template <class Pass>
auto with_directions(int width, Pass pass) {
  if (width == 0) return pass(0.0);
  if (width <= 8) return pass(Dual8());
  if (width <= 16) return pass(Dual16());
  return pass(Dual());
}

// The value of a parameter scalar (the same in every lane of a LaneDual).
template <class S>
double parameter_value(const S& x) {
  if constexpr (kIsLaneDual<S>)
    return x.v[0];
  else
    return value_of(x);
}

// A sum's value and derivative d (over the four lanes of a LaneDual).
template <class S>
double total_value(const S& x) {
  if constexpr (kIsLaneDual<S>)
    return x.v.sum();
  else
    return value_of(x);
}
template <class S>
double total_derivative(const S& x, int d) {
  if constexpr (kIsLaneDual<S>)
    return x.d[static_cast<std::size_t>(d)].sum();
  else
    return x.derivatives()[d];
}

// f() with everything it calls inlined into it (GCC's flatten). Not in the sanitizer build
// (EMADIAG_SANITIZE): flattening the instrumented Jacobian passes made this file take over 40 CPU
// minutes to compile, and the attribute changes speed only.
template <class F>
#ifndef EMADIAG_NO_FLATTEN
[[gnu::flatten]]
#endif
bool flattened(const F& f) {
  return f();
}

// Calls f(std::integral_constant<int, n>) for n in [N, 8]. With directions (n > 0) the call is
// flattened: the LaneDual arithmetic of a Jacobian pass inlined into one loop runs twice as fast;
// the plain pass (n = 0) runs 10 % slower so (both measured, doc/performance.md), and is not.
template <int N = 0, class F>
bool with_lane_width(int n, F f) {
  if constexpr (N > 8) {
    EMADIAG_CHECK(false, "at most 8 lane directions");
    return false;
  } else {
    if (n != N) return with_lane_width<N + 1>(n, f);
    const auto call = [&] { return f(std::integral_constant<int, N>()); };
    if constexpr (N > 0)
      return flattened(call);
    else
      return call();
  }
}

// Bias compensation of the one-step speed rows for the noise of the measured inputs (errors in
// variables). Each predicted speed reads the measured current and load, whose noise (sigma_i,
// sigma_F, white) enters it as h rho (g_i n_i + g_F n_F) with the shaft's input gains g =
// d omega'/d input (EmaModel::input_gains): E|r|^2 grows with the gains, and plain least squares
// shrinks them (regression dilution; on sine-constant-high the inertia came out 4-6 % high at
// every rate from 2 to 10 kHz). Subtracting that expectation,
//   g(p) = -1/2 sum_k (h rho / sigma_e)^2 (sigma_i^2 g_i^2 + sigma_F^2 g_F^2)   at each step start,
// gives the cost the expectation it has with noise-free inputs (bias-compensated least squares:
// T. Söderström, "Errors-in-variables methods in system identification", Automatica 43, 2007).
// rho^2 = 340/576: RK4's weights (1, 4, 1)/6 on the step's start, middle and end, with the
// Catmull-Rom middle (-1, 9, 9, -1)/16, weigh samples k-1 .. k+2 by (-1, 13, 13, -1)/24. The
// speed reading that starts the step is not compensated: its gain is 1 - h (b + ...)/J, whose
// effect on the friction is below its standard error here.
// Its Gauss-Newton Hessian: -sum_k a_k (sigma_i^2 dg_i dg_i' + sigma_F^2 dg_F dg_F'), without
// which the refits after leaving rows out crept to the optimum by a factor 0.55 per iteration.
double EmaOutputError::cost_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                                 Eigen::MatrixXd* hessian) const {
  if (!options_.compensate_input_noise) return LeastSquaresProblem::cost_term(q, gradient, hessian);
  const int n_main = gradient ? static_cast<int>(mechanical_columns_.size()) : 0;
  return with_directions(n_main, [&](auto scalar) {
    return input_noise_term<decltype(scalar)>(q, gradient, hessian);
  });
}

template <class S>
std::pair<S, Eigen::MatrixXd> EmaOutputError::input_gain_sums(std::size_t s_index,
                                                              const std::vector<S>& pm,
                                                              int n_main) const {
  const Series& s = data_[s_index];
  const S ta = pm[kAmbientTemperature];
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const int rows_per_step = s.has_x ? 2 : 1;
  const double vi = s.sigma_i * s.sigma_i, vf = s.sigma_f * s.sigma_f;
  S sum = constant<S>(0.0, n_main);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(n_main, n_main);
  const auto add = [&](const EmaInputs<S>& g, double count) {
    sum += count * (vi * g.current * g.current + vf * g.load_force * g.load_force);
    if constexpr (!std::is_same_v<S, double>) {
      const auto di = g.current.derivatives().head(n_main);
      const auto df = g.load_force.derivatives().head(n_main);
      outer.noalias() += count * (vi * di * di.transpose() + vf * df * df.transpose());
    }
  };
  // The base model's gains are the same at every step outside the power-flow blend (K_t / J,
  // and lead / (eta J) driving or lead eta / J back-driven): those steps are counted and their
  // gains evaluated once, at the first of each side; only the few steps inside the blend are
  // evaluated one by one.
  const auto gains_at = [&](std::size_t k) {
    const EmaState<S> x{(s.has_x ? s.x[k] : 0.0) / rpr, constant<S>(s.w[k], n_main), ta, ta};
    return model_.input_gains<S>(pm, x, EmaInputs<double>{s.i[k], s.f[k]});
  };
  std::optional<std::size_t> first_driving, first_driven;
  double driving = 0.0, driven = 0.0;
  auto excluded =
      std::lower_bound(excluded_rows_.begin(), excluded_rows_.end(), mechanical_row_[s_index]);
  for (std::size_t j = 0; j < segment_count(s); ++j) {
    const int row = mechanical_row_[s_index] + static_cast<int>(j) * rows_per_step;
    while (excluded != excluded_rows_.end() && *excluded < row) ++excluded;
    if (excluded != excluded_rows_.end() && *excluded == row) continue;
    const std::size_t k = 2 * j;
    if (effects_free_) {
      // The same test as EmaModel::input_gains (power_flow, one order of operations).
      const double flow = power_flow(value_of(rpr), s.f[k], s.w[k]);
      if (std::abs(flow) > kPowerFlowSaturated) {
        std::optional<std::size_t>& first = flow > 0.0 ? first_driving : first_driven;
        if (!first) first = k;
        (flow > 0.0 ? driving : driven) += 1.0;
        continue;
      }
    }
    add(gains_at(k), 1.0);
  }
  if (first_driving) add(gains_at(*first_driving), driving);
  if (first_driven) add(gains_at(*first_driven), driven);
  return {sum, outer};
}

template <class S>
double EmaOutputError::input_noise_term(const Eigen::VectorXd& q, Eigen::VectorXd* gradient,
                                        Eigen::MatrixXd* hessian) const {
  constexpr double kRho2 = 340.0 / 576.0;
  const int n_main = gradient ? static_cast<int>(mechanical_columns_.size()) : 0;
  const std::vector<S> pm = pass_parameters<S>(model_, q, free_, n_main,
                                               gradient ? mechanical_columns_ : std::vector<int>{});
  S total = constant<S>(0.0, n_main);
  Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(n_main, n_main);
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (segment_length(s) != 2) continue;
    const double a = -0.5 * kRho2 * std::pow(s.h / sigma_w_[s_index], 2);
    const auto [sum, recording_outer] = input_gain_sums<S>(s_index, pm, n_main);
    total += a * sum;
    outer += (2.0 * a) * recording_outer;
  }
  if (gradient) gradient->setZero(parameter_count());
  if (hessian) hessian->setZero(parameter_count(), parameter_count());
  if constexpr (!std::is_same_v<S, double>) {
    for (int d = 0; d < n_main; ++d) {
      const int c = mechanical_columns_[static_cast<std::size_t>(d)];
      (*gradient)[c] = total.derivatives()[d];
      if (hessian)
        for (int e = 0; e < n_main; ++e)
          (*hessian)(c, mechanical_columns_[static_cast<std::size_t>(e)]) = outer(d, e);
    }
  }
  return value_of(total);
}

std::vector<int> EmaOutputError::outlying_rows(const Eigen::VectorXd& r, double k,
                                               double max_fraction, bool& capped) const {
  std::vector<int> out;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (segment_length(s) != 2) continue;
    const int rows_per_step = s.has_x ? 2 : 1;
    const int r0 = mechanical_row_[s_index], r1 = thermal_row_[s_index];
    for (int channel = 0; channel < rows_per_step; ++channel) {
      std::vector<double> a;
      for (int row = r0 + channel; row < r1; row += rows_per_step) a.push_back(std::abs(r[row]));
      if (a.empty()) continue;
      std::vector<double> sorted = a;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      double level = k * 1.4826 * sorted[sorted.size() / 2];
      const auto allowed = static_cast<std::size_t>(max_fraction * static_cast<double>(a.size()));
      const auto beyond = static_cast<std::size_t>(
          std::count_if(a.begin(), a.end(), [&](double v) { return v > level; }));
      if (beyond > allowed) {
        capped = true;
        std::nth_element(sorted.begin(), sorted.end() - static_cast<std::ptrdiff_t>(allowed) - 1,
                         sorted.end());
        level = sorted[sorted.size() - allowed - 1];
      }
      for (std::size_t j = 0; j < a.size(); ++j)
        if (a[j] > level) out.push_back(r0 + channel + static_cast<int>(j) * rows_per_step);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool EmaOutputError::evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                              Eigen::MatrixXd* J) const {
  // The two per-segment nuisance directions exist only where segments are projected (longer than
  // one step); without them and without a Jacobian nothing needs a derivative, and the pass in
  // double is several times cheaper than the same arithmetic carried in Duals.
  const bool projected = std::any_of(data_.begin(), data_.end(),
                                     [&](const Series& d) { return segment_length(d) > 2; });
  r.resize(residual_count_);
  if (J) zero_unwritten_jacobian(*J);
  const int mechanical_width =
      (J ? static_cast<int>(mechanical_columns_.size()) : 0) + (projected ? 2 : 0);
  const bool ok = with_directions(mechanical_width, [&](auto scalar) {
    return mechanical_pass<decltype(scalar)>(q, r, J, projected);
  });
  if (!ok) return false;
  if (thermal_count() > 0)
    with_directions(J ? parameter_count() : 0,
                    [&](auto scalar) { thermal_pass<decltype(scalar)>(q, r, J); });
  return r.allFinite();  // a non-finite Jacobian is the caller's to check (it is 17 MB here)
}

template <class S>
bool EmaOutputError::mechanical_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J, bool projected) const {
  // Directions: the free parameters the mechanics depend on (only with a Jacobian), then the two
  // per-segment nuisances (initial angle and speed corrections).
  const int n_main = J ? static_cast<int>(mechanical_columns_.size()) : 0;
  const int nd = n_main + (projected ? 2 : 0);
  if (nd > kMaxDualDirections)
    throw InputError(fmt::format("identification: {} free parameters exceed {}", n_main,
                                 kMaxDualDirections - 2));
  const std::vector<S> pm =
      pass_parameters<S>(model_, q, free_, nd, J ? mechanical_columns_ : std::vector<int>{});
  const double ta = value_of(pm[kAmbientTemperature]);
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    // One-step rows of the base model go four at a time; what is left (fewer than four segments,
    // effects in the model, projected segments) goes one by one.
    std::size_t done = 0;
    if (in_lanes(n_main) && !projected && segment_length(s) == 2) {
      const bool ok = with_lane_width(n_main, [&](auto width) {
        return mechanical_rows_in_lanes<decltype(width)::value>(s, s_index, q, r, J, done);
      });
      if (!ok) return false;
    }
    if (!mechanical_rows<S>(s, s_index, pm, ta, n_main, nd, projected, done, r, J)) return false;
  }
  return true;
}

template <class S, class In>
void EmaOutputError::shaft_step(const std::vector<S>& pm, double ta, const StepInputs<In>& u,
                                double h, S& theta, S& omega) const {
  // RK4 as rk4_step (lib/numerics/runge_kutta.h) computes it, written out: the stage states built
  // in place, because on this hot path copies of Duals cost as much as their arithmetic (through
  // rk4_step's temporaries the 60 s base-model fit took 40 % longer).
  auto f = [&](const EmaState<S>& x, const In& i, const In& force, S& d_theta, S& d_omega) {
    const auto rr = model_.rates<S, RatesScope::kMechanics>(pm, x, EmaInputs<In>{i, force});
    d_theta = rr.derivative.theta;
    d_omega = rr.derivative.omega;
  };
  S a1, b1, a2, b2, a3, b3, a4, b4;
  f({theta, omega, S(ta), S(ta)}, u.i0, u.f0, a1, b1);
  f({theta + 0.5 * h * a1, omega + 0.5 * h * b1, S(ta), S(ta)}, u.im, u.fm, a2, b2);
  f({theta + 0.5 * h * a2, omega + 0.5 * h * b2, S(ta), S(ta)}, u.im, u.fm, a3, b3);
  f({theta + h * a3, omega + h * b3, S(ta), S(ta)}, u.i1, u.f1, a4, b4);
  theta = theta + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  omega = omega + (h / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
}

template <int N>
bool EmaOutputError::mechanical_rows_in_lanes(const Series& s, std::size_t s_index,
                                              const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                              Eigen::MatrixXd* J, std::size_t& done) const {
  using S = LaneDual<N>;
  const std::vector<S> pm =
      pass_parameters<S>(model_, q, free_, N, J ? mechanical_columns_ : std::vector<int>{});
  const double ta = parameter_value(pm[kAmbientTemperature]);
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const int rows_per_step = s.has_x ? 2 : 1;
  const std::size_t segments = segment_count(s);  // one-step: two samples each, tiling
  // Lane l's residual e goes to row `row + l rows_per_step`, its derivatives to the Jacobian.
  const auto put = [&](const S& e, Eigen::Index row) {
    for (int l = 0; l < 4; ++l) {
      r[row + l * rows_per_step] = e.v[l];
      if (J)
        for (int d = 0; d < N; ++d)
          (*J)(row + l * rows_per_step, mechanical_columns_[static_cast<std::size_t>(d)]) =
              e.d[static_cast<std::size_t>(d)][l];
    }
  };
  for (done = 0; done + 4 <= segments; done += 4) {
    const std::size_t k = 2 * done;  // segment done + l runs from sample k + 2 l
    const Lanes w1 = every_other(s.w, k + 1);
    const Lanes x0 = s.has_x ? every_other(s.x, k) : Lanes::Zero();
    const Lanes x1 = s.has_x ? every_other(s.x, k + 1) : Lanes::Zero();
    S theta = x0 / rpr, omega = S(every_other(s.w, k));
    shaft_step(pm, ta, step_inputs_every_other(s, k), s.h, theta, omega);
    const Eigen::Index row =
        mechanical_row_[s_index] + static_cast<Eigen::Index>(done) * rows_per_step;
    const S ew = (omega - w1) / sigma_w_[s_index];
    if (!ew.v.allFinite()) return false;
    put(ew, row);
    if (s.has_x) put((rpr * theta - x1) / sigma_x_[s_index], row + 1);
  }
  return true;
}

template <class S>
void EmaOutputError::thermal_pass(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                                  Eigen::MatrixXd* J) const {
  const int np = parameter_count();
  const int nd = J ? np : 1;
  const std::vector<S> pt = pass_parameters<S>(
      model_, q, free_, nd, J ? all_columns(static_cast<int>(free_.size())) : std::vector<int>{});
  std::size_t thermal_index = 0;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (!s.has_thermal) continue;
    const Eigen::Index t0 = static_cast<Eigen::Index>(free_.size() + 2 * thermal_index);
    S tw = constant<S>(q[t0], nd), tn = constant<S>(q[t0 + 1], nd);
    if constexpr (!std::is_same_v<S, double>)
      if (J) tw.derivatives()[t0] = 1.0, tn.derivatives()[t0 + 1] = 1.0;
    thermal_rows<S>(s, s_index, q, pt, nd, tw, tn, r, J);
    ++thermal_index;
  }
}

template <class S>
bool EmaOutputError::mechanical_rows(const Series& s, std::size_t s_index, const std::vector<S>& pm,
                                     double ta, int n_main, int nd_mech, bool projected,
                                     std::size_t first_segment, Eigen::VectorXd& r,
                                     Eigen::MatrixXd* J) const {
  constexpr bool kDual = !std::is_same_v<S, double>;
  const S rpr = pm[kScrewLead] / (2.0 * M_PI);
  const std::size_t L = segment_length(s);
  const int rows_per_step = s.has_x ? 2 : 1;
  const Eigen::Index n_rows = static_cast<Eigen::Index>((L - 1) * rows_per_step);
  int row = mechanical_row_[s_index] + static_cast<int>(first_segment * n_rows);
  // Derivative columns d of a segment's rows go to the Jacobian's column mechanical_columns_[d].
  const auto put = [&](Eigen::Index n_rows, const Eigen::MatrixXd& D) {
    for (int d = 0; d < n_main; ++d)
      J->col(mechanical_columns_[static_cast<std::size_t>(d)]).segment(row, n_rows) = D.col(d);
  };
  Eigen::MatrixXd seg_d(kDual ? n_rows : 0, nd_mech);
  Eigen::VectorXd seg_r(n_rows);
  for (std::size_t k0 = first_segment * segment_stride(s); k0 + L <= s.w.size();
       k0 += segment_stride(s)) {
    S theta = (s.has_x ? s.x[k0] : 0.0) / rpr, omega = constant<S>(s.w[k0], nd_mech);
    if constexpr (kDual)
      if (projected) {
        theta.derivatives()[n_main] += 1.0;
        omega.derivatives()[n_main + 1] = 1.0;
      }
    for (std::size_t j = 1; j < L; ++j) {
      shaft_step(pm, ta, step_inputs(s, k0 + j - 1), s.h, theta, omega);
      const Eigen::Index rw = static_cast<Eigen::Index>((j - 1) * rows_per_step);
      const S ew = (omega - s.w[k0 + j]) / sigma_w_[s_index];
      seg_r[rw] = value_of(ew);
      if constexpr (kDual) seg_d.row(rw) = ew.derivatives().head(nd_mech).transpose();
      if (s.has_x) {
        const S ex = (rpr * theta - s.x[k0 + j]) / sigma_x_[s_index];
        seg_r[rw + 1] = value_of(ex);
        if constexpr (kDual) seg_d.row(rw + 1) = ex.derivatives().head(nd_mech).transpose();
      }
    }
    if (!seg_r.allFinite()) return false;
    // Variable projection of the two initial-state corrections (segments of 3 samples or more;
    // a one-step segment keeps the measured state as it is).
    bool done = false;
    if constexpr (kDual)
      if (projected && L > 2) {
        const Eigen::MatrixXd N = seg_d.rightCols(2);
        const Eigen::Matrix2d NtN = N.transpose() * N;
        if (NtN.determinant() > 1e-300) {
          const Eigen::LDLT<Eigen::Matrix2d> ldlt(NtN);
          r.segment(row, n_rows) = seg_r - N * ldlt.solve(N.transpose() * seg_r);
          if (J) {
            const Eigen::MatrixXd Jm = seg_d.leftCols(n_main);
            put(n_rows, Jm - N * ldlt.solve(N.transpose() * Jm));
          }
          done = true;
        }
      }
    if (!done) {
      r.segment(row, n_rows) = seg_r;
      if constexpr (kDual)
        if (J) put(n_rows, seg_d.leftCols(n_main));
    }
    row += static_cast<int>(n_rows);
  }
  return true;
}

// Thermal: blocks of B samples; losses averaged over each block at the measured load and speed.
template <class M>
void EmaOutputError::block_heats(const Series& s, const Eigen::VectorXd& q, bool with_jacobian,
                                 Eigen::VectorXd& heat, Eigen::MatrixXd& derivatives) const {
  const int n_main = with_jacobian ? static_cast<int>(mechanical_columns_.size()) : 0;
  const std::vector<M> pm =
      pass_parameters<M>(model_, q, free_, std::max(n_main, 1),
                         with_jacobian ? mechanical_columns_ : std::vector<int>{});
  const double ta = parameter_value(pm[kAmbientTemperature]);
  const std::size_t B = block_length(s), blocks = s.w.size() / B;
  heat.resize(static_cast<Eigen::Index>(blocks));
  derivatives.setZero(with_jacobian ? heat.size() : 0, parameter_count());
  for (std::size_t b = 0; b < blocks; ++b) {
    M sum = constant<M>(0.0, std::max(n_main, 1));
    const std::size_t end = (b + 1) * B;
    if constexpr (kIsLaneDual<M>) {
      // Four samples at a time; lanes past the block's end are masked out.
      for (std::size_t k = b * B; k < end; k += 4) {
        Lanes w = Lanes::Zero(), f = Lanes::Zero(), in_block = Lanes::Zero();
        for (std::size_t l = 0; l < 4 && k + l < end; ++l)
          w[l] = s.w[k + l], f[l] = s.f[k + l], in_block[l] = 1.0;
        const auto rr = model_.rates<M, RatesScope::kLosses>(
            pm, EmaState<M>{M(0.0), M(w), M(ta), M(ta)}, EmaInputs<Lanes>{Lanes::Zero(), f});
        sum = sum + (rr.power.screw_loss + rr.power.friction_loss) * in_block;
      }
    } else {
      // the angle from the rod, as the one-step rows take it: losses that depend on the position
      // (an unmeasured spring load, a spall) are those of each sample's place on the stroke
      const M rpr = pm[kScrewLead] / (2.0 * M_PI);
      for (std::size_t k = b * B; k < end; ++k) {
        const M theta = s.has_x ? M(s.x[k] / rpr) : M(0.0);
        const auto rr = model_.rates<M, RatesScope::kLosses>(
            pm, EmaState<M>{theta, M(s.w[k]), M(ta), M(ta)}, EmaInputs<double>{0.0, s.f[k]});
        sum += rr.power.screw_loss + rr.power.friction_loss;
      }
    }
    const Eigen::Index row = static_cast<Eigen::Index>(b);
    heat[row] = total_value(sum) / static_cast<double>(B);
    if constexpr (!std::is_same_v<M, double>)
      for (int d = 0; d < n_main; ++d)
        derivatives(row, mechanical_columns_[static_cast<std::size_t>(d)]) =
            total_derivative(sum, d) / static_cast<double>(B);
  }
}

template <class S>
void EmaOutputError::thermal_rows(const Series& s, std::size_t s_index, const Eigen::VectorXd& q,
                                  const std::vector<S>& pt, int nd, S tw, S tn, Eigen::VectorXd& r,
                                  Eigen::MatrixXd* J) const {
  const int np = parameter_count();
  int row = thermal_row_[s_index];
  const std::size_t B = block_length(s), blocks = s.w.size() / B;
  const double step = static_cast<double>(B) * s.h;
  // The heat depends on the mechanical parameters only: computed with their directions alone.
  Eigen::VectorXd heats;
  Eigen::MatrixXd heat_derivatives;
  const int n_main = J ? static_cast<int>(mechanical_columns_.size()) : 0;
  if (in_lanes(n_main))
    with_lane_width(n_main, [&](auto width) {
      block_heats<LaneDual<decltype(width)::value>>(s, q, J != nullptr, heats, heat_derivatives);
      return true;
    });
  else
    with_directions(n_main, [&](auto scalar) {
      block_heats<decltype(scalar)>(s, q, J != nullptr, heats, heat_derivatives);
    });
  for (std::size_t b = 0; b < blocks; ++b) {
    S heat = constant<S>(heats[static_cast<Eigen::Index>(b)], nd);
    if constexpr (!std::is_same_v<S, double>)
      if (J) heat.derivatives().head(np) = heat_derivatives.row(static_cast<Eigen::Index>(b));
    const double i_rms = blocks_[s_index].i_rms[b];
    const auto f = [&](double, const StatePair<S>& x) {
      const auto rr = model_.rates<S>(pt, EmaState<S>{S(0.0), S(0.0), x.first, x.second},
                                      EmaInputs<double>{i_rms, 0.0});
      return StatePair<S>{rr.derivative.winding_temperature,
                          rr.derivative.nut_temperature + heat / pt[kNutHeatCapacity]};
    };
    const StatePair<S> x1 = rk4_step(f, 0.0, StatePair<S>{tw, tn}, step);
    const S &tw1 = x1.first, &tn1 = x1.second;
    // The block's mean reading against the model's mean over the block (trapezoid).
    const double scale = std::sqrt(static_cast<double>(B));
    const S ew = (0.5 * (tw + tw1) - blocks_[s_index].tw[b]) * (scale / sigma_tw_[s_index]);
    const S en = (0.5 * (tn + tn1) - blocks_[s_index].tn[b]) * (scale / sigma_tn_[s_index]);
    r[row] = value_of(ew);
    r[row + 1] = value_of(en);
    if constexpr (!std::is_same_v<S, double>)
      if (J) {
        J->row(row) = ew.derivatives().head(np).transpose();
        J->row(row + 1) = en.derivatives().head(np).transpose();
      }
    row += 2;
    tw = tw1;
    tn = tn1;
  }
}

std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>
EmaOutputError::predictions(const Eigen::VectorXd& r) const {
  // Measured and modelled values, concatenated over recordings: undo the weights of the residuals
  // (projected mechanics: the re-anchored segment predictions).
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> out;
  int row = 0;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    const std::size_t L = segment_length(s);
    for (std::size_t k0 = 0; k0 + L <= s.w.size(); k0 += segment_stride(s))
      for (std::size_t j = 1; j < L; ++j) {
        out["velocity"].first.push_back(s.w[k0 + j]);
        out["velocity"].second.push_back(s.w[k0 + j] + r[row++] * sigma_w_[s_index]);
        if (s.has_x) {
          out["position"].first.push_back(s.x[k0 + j]);
          out["position"].second.push_back(s.x[k0 + j] + r[row++] * sigma_x_[s_index]);
        }
      }
    if (!s.has_thermal) continue;
    const std::size_t B = block_length(s), blocks = s.w.size() / B;
    for (std::size_t b = 0; b < blocks; ++b) {
      const double mw = blocks_[s_index].tw[b], mn = blocks_[s_index].tn[b];
      const double scale = std::sqrt(static_cast<double>(B));
      out["temp_motor"].first.push_back(mw);
      out["temp_motor"].second.push_back(mw + r[row++] * sigma_tw_[s_index] / scale);
      out["temp_nut"].first.push_back(mn);
      out["temp_nut"].second.push_back(mn + r[row++] * sigma_tn_[s_index] / scale);
    }
  }
  return out;
}

std::vector<ResidualRow> EmaOutputError::row_info() const {
  std::vector<ResidualRow> out;
  out.reserve(static_cast<std::size_t>(residual_count_));
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    const std::size_t L = segment_length(s), n = s.w.size();
    const auto at = [&](const char* channel, std::size_t k) {
      const std::size_t a = k > 0 ? k - 1 : k, b = std::min(n - 1, k + 1);
      return ResidualRow{
          channel,
          s_index,
          static_cast<double>(k) * s.h,
          s.w[k],
          (s.w[b] - s.w[a]) / (static_cast<double>(b - a) * s.h),
          model_.load_force(s.has_x ? s.x[k] / model_.rod_per_radian() : 0.0, s.w[k], s.f[k]),
          s.i[k],
          s.has_thermal ? s.tn[k] : NAN,
          s.has_x ? s.x[k] : NAN};
    };
    for (std::size_t k0 = 0; k0 + L <= n; k0 += segment_stride(s))
      for (std::size_t j = 1; j < L; ++j) {
        out.push_back(at("velocity", k0 + j));
        if (s.has_x) out.push_back(at("position", k0 + j));
      }
    if (!s.has_thermal) continue;
    const std::size_t B = block_length(s), blocks = n / B;
    for (std::size_t b = 0; b < blocks; ++b) {
      out.push_back(at("temp_motor", b * B + B / 2));
      out.push_back(at("temp_nut", b * B + B / 2));
    }
  }
  return out;
}

}  // namespace

namespace {

// Which parameters are fitted: all but the fixed ones, those the recordings cannot inform (no
// temperatures, no position) and shape parameters; with a warning for each held automatically.
std::vector<int> free_parameters(const EmaModel& start, const std::vector<Series>& data,
                                 const IdentificationOptions& options,
                                 std::vector<std::string>& warnings) {
  const bool thermal =
      std::all_of(data.begin(), data.end(), [](const Series& s) { return s.has_thermal; });
  const bool kinematic =
      std::any_of(data.begin(), data.end(), [](const Series& s) { return s.has_x; });
  const bool parity =
      std::all_of(data.begin(), data.end(), [](const Series& s) { return s.has_x; });
  const ParameterSet& ps = start.parameters();
  std::vector<int> free;
  for (const std::string& name : options.fixed) ps.index(name);  // unknown names fail here
  for (std::size_t j = 0; j < ps.size(); ++j) {
    const Parameter& p = ps.all()[j];
    const std::string& name = p.name;
    bool fix = std::count(options.fixed.begin(), options.fixed.end(), name) > 0;
    if (!thermal && p.is_thermal() && !fix) {
      warnings.push_back(
          fmt::format("{} held fixed: the recording has no temperature channels", name));
      fix = true;
    }
    if (!kinematic && name == "screw_lead_m" && !fix) {
      warnings.push_back("screw_lead_m held fixed: the recording has no position channel");
      fix = true;
    }
    if (p.spec.role == ParameterRole::kinematic_play) {
      // estimated after the fit, on the kinematic parity (identify_kinematic_play)
      if (!fix && !parity)
        warnings.push_back(
            fmt::format("{} held fixed: the kinematic parity that estimates it needs position "
                        "and velocity in every recording",
                        name));
      fix = true;
    } else if (p.is_shape() && !p.spec.fitted_by_identification) {
      if (!fix)
        warnings.push_back(fmt::format("{} held fixed: a shape parameter, not fitted here", name));
      fix = true;
    }
    if (!fix) free.push_back(static_cast<int>(j));
  }
  return free;
}

std::vector<Series> series_of(const std::vector<Recording>& recordings, LoadChannel load) {
  if (recordings.empty()) throw InputError("identification needs at least one recording");
  std::vector<Series> data;
  for (std::size_t k = 0; k < recordings.size(); ++k)
    data.push_back(series_of(recordings[k], k, load));
  return data;
}

// The start vector and bounds: free parameters, then each thermal recording's initial temperatures.
void start_and_bounds(const EmaModel& start, const std::vector<Series>& data,
                      const std::vector<int>& free, Eigen::VectorXd& q0, Eigen::VectorXd& lo,
                      Eigen::VectorXd& hi, std::vector<std::string>& names) {
  const ParameterSet& ps = start.parameters();
  const auto thermal =
      std::count_if(data.begin(), data.end(), [](const Series& s) { return s.has_thermal; });
  const auto np = static_cast<Eigen::Index>(free.size() + 2 * static_cast<std::size_t>(thermal));
  q0.resize(np), lo.resize(np), hi.resize(np);
  for (std::size_t j = 0; j < free.size(); ++j) {
    const Parameter& p = ps.all()[static_cast<std::size_t>(free[j])];
    q0[static_cast<Eigen::Index>(j)] = p.value;
    lo[static_cast<Eigen::Index>(j)] = p.min;
    hi[static_cast<Eigen::Index>(j)] = p.max;
    names.push_back(p.name);
  }
  std::size_t t = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (!data[k].has_thermal) continue;
    const Eigen::Index at = static_cast<Eigen::Index>(free.size() + 2 * t++);
    q0[at] = data[k].tw.front();
    q0[at + 1] = data[k].tn.front();
    lo[at] = lo[at + 1] = 200.0;
    hi[at] = hi[at + 1] = 400.0;
    names.push_back(fmt::format("initial_winding_temperature_K[{}]", k + 1));
    names.push_back(fmt::format("initial_nut_temperature_K[{}]", k + 1));
  }
}

// The free parameter (an index into `active`, below `parameters`) whose standard error, from
// the inverse `cov` of J'J on the active columns, is the largest multiple of its scale; and that
// multiple.
std::pair<std::size_t, double> least_determined(const Eigen::MatrixXd& cov,
                                                const std::vector<int>& active,
                                                const Eigen::VectorXd& scale, int parameters) {
  std::pair<std::size_t, double> worst{0, -1.0};
  for (std::size_t a = 0; a < active.size(); ++a) {
    if (active[a] >= parameters) continue;  // the nuisance initial temperatures are never held
    const auto i = static_cast<Eigen::Index>(a);
    const double ratio = std::sqrt(std::max(cov(i, i), 0.0)) / scale[active[a]];
    if (ratio > worst.second) worst = {a, ratio};
  }
  return worst;
}

// The warning for a parameter held as undetermined: the error it would have had, and the active
// column it is most correlated with when beyond max_correlation.
std::string held_warning(const Parameter& p, double standard_error, const Eigen::MatrixXd& cov,
                         std::size_t a, const std::vector<std::string>& names,
                         const std::vector<int>& active, double max_correlation) {
  const auto i = static_cast<Eigen::Index>(a);
  std::string partner;
  double rho_max = max_correlation;
  for (std::size_t b = 0; b < active.size(); ++b) {
    const auto j = static_cast<Eigen::Index>(b);
    const double rho = cov(i, j) / (std::sqrt(cov(i, i)) * std::sqrt(cov(j, j)));
    if (b != a && std::abs(rho) > rho_max)
      rho_max = std::abs(rho),
      partner = fmt::format(", trading off against {} (rho = {:+.4f})",
                            names[static_cast<std::size_t>(active[b])], rho);
  }
  const std::string how = standard_error > 1e100 ? std::string("does not determine it at all")
                                                 : fmt::format("determines it only to +-{:.3g} {}",
                                                               standard_error, p.unit);
  return fmt::format(
      "{} held at its start {:g} {}: the recording {}{}; fix it from a datasheet, or record what "
      "informs it (--fit-undetermined fits it anyway)",
      p.name, p.value, p.unit, how, partner);
}

// options.hold_undetermined: of `free`, the parameters the fit keeps, after holding those the
// recordings cannot determine at the start (IdentificationOptions), each with a warning.
std::vector<int> hold_undetermined(const EmaModel& start, const std::vector<Series>& data,
                                   const std::vector<int>& free,
                                   const IdentificationOptions& options,
                                   IdentificationResult& result) {
  if (!options.hold_undetermined || free.empty()) return free;
  const EmaOutputError problem(start, data, free, options);
  Eigen::VectorXd q0, lo, hi, r;
  std::vector<std::string> names;
  start_and_bounds(start, data, free, q0, lo, hi, names);
  Eigen::MatrixXd J;
  if (!problem.jacobian(q0, r, J) || !J.allFinite()) return free;  // the solve says why
  const Eigen::MatrixXd H = problem.normal_matrix(J);
  // A free parameter's scale: its start, or its typical magnitude when that is larger (a
  // friction added at 0 is judged on the catalog's 0.05 N m, not on nothing). The initial
  // temperatures have none: they are never held.
  Eigen::VectorXd scale(static_cast<Eigen::Index>(free.size()));
  for (std::size_t j = 0; j < free.size(); ++j) {
    const Parameter& p = start.parameters().all()[static_cast<std::size_t>(free[j])];
    scale[static_cast<Eigen::Index>(j)] =
        std::max({std::abs(p.value), std::abs(p.typical), 1e-3 * (p.max - p.min)});
  }
  std::vector<int> active(static_cast<std::size_t>(q0.size()));
  std::iota(active.begin(), active.end(), 0);
  const int parameters = static_cast<int>(free.size());
  while (true) {
    const Eigen::MatrixXd cov = NormalizedGram(H(active, active)).covariance();
    const auto [a, ratio] = least_determined(cov, active, scale, parameters);
    if (!(ratio > options.max_prior_relative_stderr)) break;
    const Parameter& p = start.parameters().all()[static_cast<std::size_t>(free[active[a]])];
    result.warnings.push_back(
        held_warning(p, ratio * scale[active[a]], cov, a, names, active, options.max_correlation));
    result.held_undetermined.push_back(p.name);
    active.erase(active.begin() + static_cast<std::ptrdiff_t>(a));
  }
  std::vector<int> kept;
  for (int c : active)
    if (c < parameters) kept.push_back(free[static_cast<std::size_t>(c)]);
  return kept;
}

}  // namespace

double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat) {
  EMADIAG_CHECK(y.size() == yhat.size(), "one prediction per measurement");
  double mean = 0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double e = 0, d = 0;
  for (std::size_t k = 0; k < y.size(); ++k)
    e += (y[k] - yhat[k]) * (y[k] - yhat[k]), d += (y[k] - mean) * (y[k] - mean);
  return d > 0 ? 100.0 * (1.0 - std::sqrt(e / d)) : NAN;
}

std::string fit_text(double fit_percent, int decimals) {
  return std::isfinite(fit_percent) ? fmt::format("{:.{}f}", fit_percent, decimals) : "n/a";
}

DerivativeCheck check_identification_derivatives(const EmaModel& start,
                                                 const std::vector<Recording>& recordings,
                                                 const IdentificationOptions& options) {
  const std::vector<Series> data = series_of(recordings, load_channel_for(start));
  std::vector<std::string> warnings, names;
  const std::vector<int> free = free_parameters(start, data, options, warnings);
  const EmaOutputError problem(start, data, free, options);
  Eigen::VectorXd q0, lo, hi, r1, r2;
  start_and_bounds(start, data, free, q0, lo, hi, names);
  Eigen::MatrixXd Ja, Jf;
  problem.jacobian(q0, r1, Ja);
  problem.finite_difference_jacobian(q0, r2, Jf);
  const Eigen::MatrixXd H = problem.normal_matrix(Ja), dense = Ja.transpose() * Ja;
  DerivativeCheck c{(Ja - Jf).cwiseAbs().maxCoeff(),   Jf.cwiseAbs().maxCoeff(),
                    static_cast<int>(Ja.rows()),       static_cast<int>(Ja.cols()),
                    (H - dense).cwiseAbs().maxCoeff(), dense.cwiseAbs().maxCoeff()};
  Eigen::VectorXd g;
  problem.cost_term(q0, &g, nullptr);
  c.max_term_gradient_difference =
      (g - problem.finite_difference_cost_term_gradient(q0)).cwiseAbs().maxCoeff();
  c.max_term_gradient_entry = g.cwiseAbs().maxCoeff();
  return c;
}

namespace {

// Steps where the current or the load jumps within one sample (its third difference above
// kUnresolvedStep times the difference's noise, sqrt(20) sigma): the one-step prediction's
// mid-step inputs cannot follow them. Smooth recordings have one or two such steps, at the start
// from rest (the first step read with its own clamped stencil: on 10 s of nominal sine-spring-high
// at 1 kHz that step missed by 97 sigma and carried half the base model's refit gain); a
// constant load reversing with a triangle's speed has one or two per reversal.
constexpr double kUnresolvedStep = 30.0;
constexpr std::size_t kUnresolvedAllowed = 5;

// The unresolved steps' sample indices k (the jump lies between samples k and k + 1), per
// recording, in increasing order.
std::vector<std::vector<std::size_t>> unresolved_steps(const std::vector<Series>& data) {
  std::vector<std::vector<std::size_t>> out(data.size());
  for (std::size_t r = 0; r < data.size(); ++r) {
    const Series& s = data[r];
    for (const auto& [u, sigma] : {std::pair{&s.i, s.sigma_i}, std::pair{&s.f, s.sigma_f}}) {
      const double level = kUnresolvedStep * std::sqrt(20.0) * sigma;
      const std::vector<double>& v = *u;
      // k = 0 with the stencil the first step reads (sample 0 for the missing sample -1, as
      // step_inputs clamps it): a start from rest jumps there.
      for (std::size_t k = 0; k + 2 < v.size(); ++k)
        if (std::abs(v[k + 2] - 3.0 * v[k + 1] + 3.0 * v[k] - v[k > 0 ? k - 1 : 0]) > level)
          out[r].push_back(k);
    }
    std::sort(out[r].begin(), out[r].end());
  }
  return out;
}

void warn_unresolved_inputs(const std::vector<Series>& data, std::vector<std::string>& warnings) {
  const std::vector<std::vector<std::size_t>> steps = unresolved_steps(data);
  for (std::size_t r = 0; r < data.size(); ++r)
    if (steps[r].size() > kUnresolvedAllowed)
      warnings.push_back(fmt::format(
          "recording {}: the current or load jumps within one sample at {} steps (the first at "
          "{:.3f} s; e.g. a constant load reversing with the speed): the one-step prediction "
          "does not resolve them, so expect the inertia and friction to be biased, and "
          "spurious effects named near those instants (doc/identification.md, known limits)",
          r + 1, steps[r].size(), static_cast<double>(steps[r].front()) * data[r].h));
}

// A well-determined estimate (small standard error) that a handful of rows carry: leaving out
// its 0.1 % most influential rows (1 to 50) moves it by more than 3 standard errors and by more
// than max_few_rows_shift of its value. The standard error assumes the model right at every row;
// at such rows it is usually not (inputs the samples do not resolve), so the estimate is less
// certain than it says. Only at a converged solution: the shifts are Newton steps from a minimum,
// and away from one the remaining gradient moves every estimate (a 12 s warm run with every
// thermal parameter free stops at the iteration limit, and all three mechanical estimates read as
// resting on 36 rows).
void flag_estimates_resting_on_few_rows(const EmaOutputError& problem, const std::vector<int>& free,
                                        const LeastSquaresSummary& s, double max_shift,
                                        std::vector<ParameterEstimate>& estimates) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!s.converged || s.standard_errors.size() == 0 || !problem.jacobian(s.parameters, r, J) ||
      !J.allFinite())
    return;
  const int k =
      std::clamp(static_cast<int>(std::lround(1e-3 * static_cast<double>(r.size()))), 1, 50);
  if (k >= r.size()) return;
  const FewRowsInfluence influence = influence_of_few_rows(J, r, problem.normal_matrix(J), k);
  std::vector<ResidualRow> rows;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = estimates[static_cast<std::size_t>(free[f])];
    const double shift = influence.shift[static_cast<Eigen::Index>(f)];
    if (!e.flags.empty() || !(e.standard_error > 0.0) ||
        std::abs(shift) <= std::max(3.0 * e.standard_error, max_shift * std::abs(e.value)))
      continue;
    if (rows.empty()) rows = problem.row_info();
    const ResidualRow& first = rows[static_cast<std::size_t>(influence.first[f])];
    const std::string without =
        std::isfinite(shift)
            ? fmt::format("would move by {:+.1f} % ({:.0f} standard errors)",
                          100.0 * shift / std::abs(e.value), std::abs(shift) / e.standard_error)
            : std::string("would not be determined at all");
    e.flags.push_back(fmt::format(
        "rests on a few instants: without its {} most influential of {} rows (the first at "
        "{:.3f} s, {}) it {}, which its standard error does not show (the model misses there, "
        "e.g. inputs the samples do not resolve): record more excitation, or fix it from the "
        "datasheet",
        k, r.size(), first.time_s, first.channel, without));
  }
}

// An estimate whose information the input-noise compensation mostly cancels. The compensated
// fit's curvature is J'J + T, T the term's (negative) Gauss-Newton Hessian: the part of J'J that
// the current's and load's noise makes. Where T takes a large share of a parameter's curvature,
// the data inform it mainly through that noise: its value then depends on how well the noise
// levels are known, and the fits scatter far beyond their standard errors (sine-spring at 1-2
// kHz: the inertia +4 to +50 %, at 2-13 standard errors). The standard errors' ratio measures
// the share: for one parameter, se / se_plain = B / A = 1 / (1 - share).
void flag_estimates_resting_on_the_noise_model(const std::vector<int>& free,
                                               const LeastSquaresSummary& s, double max_share,
                                               std::vector<ParameterEstimate>& estimates) {
  // No uncertainty (a solve that failed before it) leaves both empty: nothing to compare.
  if (s.standard_errors.size() == 0 ||
      s.standard_errors_without_term.size() != s.standard_errors.size())
    return;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = estimates[static_cast<std::size_t>(free[f])];
    const double plain = s.standard_errors_without_term[static_cast<Eigen::Index>(f)];
    const double ratio = e.standard_error / plain;
    if (!e.flags.empty() || !(plain > 0.0) || !std::isfinite(ratio) ||
        ratio <= 1.0 / (1.0 - max_share))
      continue;
    e.flags.push_back(fmt::format(
        "rests on the input-noise model: compensating the current's and load's noise cancels "
        "{:.0f} % of its information here (its standard error is {:.2f}x plain least squares'), "
        "so its value depends on how well that noise is known, beyond what its standard error "
        "shows: record faster (one step then integrates less of the inputs' noise) or with more "
        "excitation, or fix it from the datasheet",
        100.0 * (1.0 - 1.0 / ratio), ratio));
  }
}

}  // namespace

std::vector<std::vector<double>> unresolved_input_times(const std::vector<Recording>& recordings) {
  const std::vector<Series> data = series_of(recordings, LoadChannel::kOptional);
  const std::vector<std::vector<std::size_t>> steps = unresolved_steps(data);
  std::vector<std::vector<double>> out(data.size());
  for (std::size_t r = 0; r < data.size(); ++r)
    for (std::size_t k : steps[r]) out[r].push_back(static_cast<double>(k) * data[r].h);
  return out;
}

std::vector<std::string> input_resolution_warnings(const std::vector<Recording>& recordings) {
  std::vector<std::string> warnings;
  warn_unresolved_inputs(series_of(recordings, LoadChannel::kOptional), warnings);
  return warnings;
}

namespace {

// A refit starts at an optimum, where the gradient is small and Ipopt's gradient-based rule
// leaves the cost unscaled: its tolerances then ask a cost of 10^4 for a gradient the round-off
// cannot give, and it backtracked to its iteration limit. A refit's cost is scaled per row
// instead (chi^2 / rows ~ 1), and it stops on the cost change at a KKT error below 1e-4.
LeastSquaresOptions refit_options(const EmaOutputError& problem,
                                  const IdentificationOptions& options) {
  LeastSquaresOptions refit = options.solver;
  refit.objective_scale = 1.0 / static_cast<double>(problem.active_residual_count());
  refit.acceptable_tolerance = std::max(refit.acceptable_tolerance, 1e-4);
  return refit;
}

// Refits without the outlying one-step rows beyond `sigma` until the set of them stays; s adds up
// the solves' iterations, evaluations and time. True when a channel had more rows beyond than
// options.max_outlier_fraction allows (only the largest were left out).
bool refit_without_outlying_rows(EmaOutputError& problem, const Eigen::VectorXd& lo,
                                 const Eigen::VectorXd& hi, const IdentificationOptions& options,
                                 double sigma, LeastSquaresSummary& s) {
  bool capped = false;
  for (int round = 0; round < options.max_outlier_rounds; ++round) {
    Eigen::VectorXd r;
    if (!s.converged || !problem.residuals_of_every_row(s.parameters, r)) break;
    std::vector<int> rows = problem.outlying_rows(r, sigma, options.max_outlier_fraction, capped);
    if (rows == problem.left_out_rows()) break;
    problem.leave_out_rows(std::move(rows));
    LeastSquaresSummary next =
        solve_least_squares(problem, s.parameters, lo, hi, refit_options(problem, options));
    next.iterations += s.iterations;
    next.cost_evaluations += s.cost_evaluations;
    next.jacobian_evaluations += s.jacobian_evaluations;
    next.global_evaluations += s.global_evaluations;
    next.global_cost = s.global_cost;
    next.initial_cost = s.initial_cost;
    next.seconds += s.seconds;
    next.residual_seconds += s.residual_seconds;
    next.jacobian_seconds += s.jacobian_seconds;
    s = std::move(next);
  }
  return capped;
}

// The refits above at options.outlier_sigma, and a warning that says how many rows are out.
void leave_out_outlying_rows(EmaOutputError& problem, const Eigen::VectorXd& lo,
                             const Eigen::VectorXd& hi, const IdentificationOptions& options,
                             IdentificationResult& result) {
  if (!(options.outlier_sigma > 0.0)) return;
  const bool capped =
      refit_without_outlying_rows(problem, lo, hi, options, options.outlier_sigma, result.summary);
  const std::vector<int>& left = problem.left_out_rows();
  result.left_out_rows = static_cast<int>(left.size());
  if (left.empty()) return;
  const std::vector<ResidualRow> rows = problem.row_info();
  const ResidualRow& first = rows[static_cast<std::size_t>(left.front())];
  result.warnings.push_back(fmt::format(
      "left out {} of {} rows, one-step rows beyond {:g} robust sigmas (the first at {:.3f} s, "
      "{}): "
      "steps whose inputs move within a sample, e.g. the start from rest{}",
      left.size(), problem.residual_count(), options.outlier_sigma, first.time_s, first.channel,
      capped ? fmt::format("; more rows than {:g} % of a channel lie beyond, so only the largest "
                           "are left out: the model misses broadly (a missing effect? see "
                           "emadiag explain)",
                           100.0 * options.max_outlier_fraction)
             : std::string()));
}

// An estimate that the choice of left-out rows decides: refitted from the solution with the rows
// beyond 3/4 of outlier_sigma left out instead (the same rounds until the set stays), it moves by
// more than 3 standard errors and more than max_few_rows_shift of its value. Its information then
// sits in the few steps that are left out or kept (on sine-spring at 1 kHz the inertia moves by
// -3.4 %, 3 standard errors; from 2 to 10 kHz, and on sine-constant at every rate, it stays
// under the bar), so its standard error overstates how well the recording pins it down. The check
// costs one more refit, only when the tighter level leaves out other rows.
void flag_estimates_moving_with_the_left_out_rows(EmaOutputError& problem,
                                                  const Eigen::VectorXd& lo,
                                                  const Eigen::VectorXd& hi,
                                                  const IdentificationOptions& options,
                                                  const std::vector<int>& free,
                                                  IdentificationResult& result) {
  const LeastSquaresSummary& s = result.summary;
  if (!(options.outlier_sigma > 0.0) || !s.converged || s.standard_errors.size() == 0) return;
  const double tighter = 0.75 * options.outlier_sigma;
  LeastSquaresSummary probe = s;
  const std::vector<int> kept = problem.left_out_rows();
  refit_without_outlying_rows(problem, lo, hi, options, tighter, probe);
  const bool moved = problem.left_out_rows() != kept;
  problem.leave_out_rows(kept);
  if (!moved || !probe.converged || probe.standard_errors.size() == 0) return;
  for (std::size_t f = 0; f < free.size(); ++f) {
    ParameterEstimate& e = result.parameters[static_cast<std::size_t>(free[f])];
    const auto i = static_cast<Eigen::Index>(f);
    const double shift = probe.parameters[i] - s.parameters[i];
    const double se = std::max(s.standard_errors[i], probe.standard_errors[i]);
    if (!e.flags.empty() || !(se > 0.0) ||
        std::abs(shift) <= std::max(3.0 * se, options.max_few_rows_shift * std::abs(e.value)))
      continue;
    e.flags.push_back(fmt::format(
        "depends on which outlying rows are left out: with those beyond {:g} instead of {:g} "
        "robust sigmas out it moves by {:+.1f} % ({:.0f} standard errors), which its standard "
        "error does not show (its information sits in the few steps left out, e.g. the start "
        "from rest or the power-flow switches, which the samples do not resolve): record faster "
        "or more excitation, or fix it from the datasheet",
        tighter, options.outlier_sigma, 100.0 * shift / std::abs(e.value), std::abs(shift) / se));
  }
}

// "Not determined" or "poorly determined" when the standard error exceeds max_relative_stderr of
// the value; true when it flagged.
bool flag_relative_standard_error(const IdentificationOptions& options, ParameterEstimate& e) {
  if (e.standard_error <= options.max_relative_stderr * std::abs(e.value)) return false;
  e.flags.push_back(
      e.standard_error > 1e4 * std::abs(e.value) || !std::isfinite(e.standard_error)
          ? std::string("not determined at all by this recording (standard error beyond "
                        "10^4 times the value)")
          : fmt::format("poorly determined: standard error {:.3g} is {:.0f} % of the value",
                        e.standard_error, 100.0 * e.standard_error / std::abs(e.value)));
  return true;
}

// The play between nut and rod, on the kinematic parity (estimation/kinematic_parity.h) with the
// identified lead: the one-step rows restart from the measured rod and cannot see it. Only when
// the model has a play (ParameterRole::kinematic_play) that is not held, and the recordings have
// position and velocity.
void identify_kinematic_play(const std::vector<Recording>& recordings,
                             const IdentificationOptions& options, IdentificationResult& result) {
  const Parameter* play = result.model.kinematic_play();
  if (!play || !has_kinematic_parity(recordings) ||
      std::count(options.fixed.begin(), options.fixed.end(), play->name) > 0)
    return;
  const std::string name = play->name;
  const double min = play->min, max = play->max;
  const KinematicParity p = kinematic_parity_of(result.model, recordings, true);
  for (ParameterEstimate& e : result.parameters)
    if (e.name == name) {
      e.value = std::clamp(p.gap_m, min, max);
      e.standard_error = p.gap_stderr_m;
      e.fixed = false;
      if (flag_relative_standard_error(options, e))
        e.flags.back() += " (on the kinematic parity: the recording needs position reversals)";
      result.model.parameters().set_value(name, e.value);
    }
}

// The estimate of free parameter p (column f of the fit) with its flags in words: at a bound,
// a large relative standard error, correlated beyond options.max_correlation with another.
ParameterEstimate estimate_of(const Parameter& p, Eigen::Index f, const std::vector<int>& free,
                              const ParameterSet& ps, const LeastSquaresSummary& s,
                              const IdentificationOptions& options) {
  // Ipopt may end a hair outside a bound (its bound relaxation): report the bounded value.
  ParameterEstimate e{p.name, p.unit, std::clamp(s.parameters[f], p.min, p.max), 0.0, p.value,
                      false,  {}};
  e.standard_error = s.standard_errors.size() ? s.standard_errors[f] : NAN;
  const double range = p.max - p.min;
  if (e.value - p.min < options.bound_tolerance * range ||
      p.max - e.value < options.bound_tolerance * range)
    e.flags.push_back(fmt::format(
        "at its bound ({} in [{}, {}]): the optimum lies outside, or the data do not pull "
        "it inward",
        e.value, p.min, p.max));
  flag_relative_standard_error(options, e);
  for (std::size_t g = 0; g < free.size(); ++g)
    if (static_cast<Eigen::Index>(g) != f && s.correlation.size() &&
        std::abs(s.correlation(f, static_cast<Eigen::Index>(g))) > options.max_correlation)
      e.flags.push_back(
          fmt::format("correlated with {} (rho = {:+.4f}): this recording cannot separate them",
                      ps.all()[static_cast<std::size_t>(free[g])].name,
                      s.correlation(f, static_cast<Eigen::Index>(g))));
  return e;
}

// The flattest direction of the scaled J'J, in words: who trades off against whom (nothing when
// every direction is determined).
void warn_flattest_direction(const LeastSquaresSummary& s, const std::vector<std::string>& names,
                             std::vector<std::string>& warnings) {
  // The eigenvalues are of the unit-diagonal J'J (least_squares.h): on the tests' recordings an
  // exact collinearity gives 1e-16, b against T_c at constant speed 4e-7, and every direction a
  // recording determines 1.4e-4 or more.
  if (!(s.jtj_eigenvalues.size() > 1 && s.jtj_eigenvalues.maxCoeff() > 0 &&
        s.jtj_eigenvalues[0] < 1e-6 * s.jtj_eigenvalues.maxCoeff()))
    return;
  Eigen::VectorXd v = s.jtj_eigenvectors.col(0);
  const double largest = v.cwiseAbs().maxCoeff();
  // An eigenvector's sign is arbitrary: the first parameter taking part is the one "rising", so
  // the sentence does not change with round-off.
  for (Eigen::Index j = 0; j < v.size(); ++j)
    if (std::abs(v[j]) > 0.2 * largest) {
      if (v[j] < 0) v = -v;
      break;
    }
  std::vector<std::string> up, down;
  for (Eigen::Index j = 0; j < v.size(); ++j)
    if (std::abs(v[j]) > 0.2 * largest)
      (v[j] > 0 ? up : down).push_back(names[static_cast<std::size_t>(j)]);
  const std::string advice = "fix one from the datasheet or record more excitation";
  if (up.size() + down.size() == 1) {
    warnings.push_back(fmt::format("{} is not determined by this recording: {}",
                                   up.empty() ? down[0] : up[0], advice));
  } else if (up.size() == 2 && down.empty()) {
    warnings.push_back(
        fmt::format("{} and {} only enter together here (as their ratio): the data cannot tell "
                    "them apart; {}",
                    up[0], up[1], advice));
  } else if (up.size() == 1 && down.size() == 1) {
    warnings.push_back(
        fmt::format("{} and {} trade off against each other here (one up, the other down, the "
                    "fit unchanged): {}",
                    up[0], down[0], advice));
  } else if (down.empty()) {
    warnings.push_back(
        fmt::format("{} rising together leave the fit unchanged: {}", fmt::join(up, ", "), advice));
  } else {
    warnings.push_back(fmt::format("{} rising against {} falling leaves the fit unchanged: {}",
                                   fmt::join(up, ", "), fmt::join(down, ", "), advice));
  }
}

}  // namespace

namespace {

// A measured output that never changes is a stuck or dead sensor: its noise cannot be estimated
// (sigma at the 1e-12 floor), and its rows would outweigh every other by 10^20 and more. compare
// and explain take such a recording (explain calls it a sensor fault); identification refuses it.
void require_varying_outputs(const std::vector<Series>& data) {
  for (std::size_t k = 0; k < data.size(); ++k) {
    const Series& s = data[k];
    const std::pair<const char*, const std::vector<double>*> outputs[] = {
        {"position", &s.x}, {"temp_motor", &s.tw}, {"temp_nut", &s.tn}};
    for (const auto& [name, y] : outputs)
      if (!y->empty() &&
          std::all_of(y->begin(), y->end(), [&](double v) { return v == y->front(); }))
        throw InputError(fmt::format(
            "recording {}: {} reads {} at every sample (a stuck or dead sensor?): identification "
            "cannot weigh it; leave the column out of the file, or check the sensor",
            k + 1, name, y->front()));
  }
}

}  // namespace

bool has_rod_position(const Recording& recording) {
  const RateGroup* g = recording.group_of("velocity");
  return g && g->has("position");
}

bool has_temperatures(const Recording& recording) {
  const RateGroup* g = recording.group_of("velocity");
  return g && g->has("temp_motor") && g->has("temp_nut");
}

void require_rotor_angle(const EmaModel& model, const std::vector<Recording>& recordings) {
  for (const Effect* e : model.effects()) {
    if (!e->depends_on_rotor_angle()) continue;
    for (std::size_t k = 0; k < recordings.size(); ++k) {
      if (recordings[k].group_of("velocity") && !has_rod_position(recordings[k]))
        throw InputError(fmt::format(
            "recording {}: the model's {} depends on the rotor angle, which the one-step "
            "prediction takes from channel 'position' (the rod position), and the recording has "
            "none: record the position, or use a model without {}",
            k + 1, e->name(), e->name()));
    }
  }
}

// A fit that stopped before converging (Ipopt's iteration limit, or its step computation failing
// on a flat direction) is tried once more: the parameters the recordings cannot determine at the
// best point found (hold_undetermined's test there, not at the start) are held at their start
// values and the rest refitted from that point. On 20 s of foreign recordings whose temperatures
// start off their steady state, the thermal resistances and the ambient trade off exactly
// (rho = -1.0000), and the first fit wandered to an ambient of 257 K before failing. The second
// fit is kept when it converges; the warnings say what was held and why.
struct SecondFit {
  std::vector<int> free;
  std::unique_ptr<EmaModel> start;  // the problem reads it: it lives as long
  std::unique_ptr<EmaOutputError> problem;
  Eigen::VectorXd lo, hi;
};
std::optional<SecondFit> refit_holding_what_the_fit_left_undetermined(
    const EmaModel& start, const std::vector<Series>& data, const std::vector<int>& free,
    const IdentificationOptions& options, IdentificationResult& result) {
  const LeastSquaresSummary first = result.summary;
  if (first.converged || !options.hold_undetermined || first.parameters.size() == 0)
    return std::nullopt;
  EmaModel at_best = start;
  for (std::size_t j = 0; j < free.size(); ++j)
    at_best.parameters().set_value(start.parameters().all()[static_cast<std::size_t>(free[j])].name,
                                   first.parameters[static_cast<Eigen::Index>(j)]);
  IdentificationResult held;
  SecondFit out;
  out.free = hold_undetermined(at_best, data, free, options, held);
  if (out.free.size() == free.size()) return std::nullopt;
  for (const std::string& name : held.held_undetermined)
    at_best.parameters().set_value(name, start.parameter(name));
  out.start = std::make_unique<EmaModel>(std::move(at_best));
  out.problem = std::make_unique<EmaOutputError>(*out.start, data, out.free, options, &start);
  Eigen::VectorXd q0;
  std::vector<std::string> names;
  start_and_bounds(*out.start, data, out.free, q0, out.lo, out.hi, names);
  LeastSquaresSummary second =
      solve_least_squares(*out.problem, q0, out.lo, out.hi, options.solver);
  if (!second.converged) return std::nullopt;
  std::vector<std::string> what;
  for (const std::string& name : held.held_undetermined)
    what.push_back(fmt::format("{} (held at {:g}, the start)", name, start.parameter(name)));
  result.warnings.push_back(fmt::format(
      "a first fit stopped before converging ({}); at its best point the recordings do not "
      "determine {}: the rest was refitted from there; fix them from a datasheet, or record what "
      "informs them",
      first.message, fmt::join(what, ", ")));
  result.held_undetermined.insert(result.held_undetermined.end(), held.held_undetermined.begin(),
                                  held.held_undetermined.end());
  result.free_names = std::move(names);
  second.iterations += first.iterations;
  result.summary = std::move(second);
  return out;
}

// Where the model estimates the load (an effect that models_the_load), what it took the load to
// be, per recording, in the effect's own words (EffectTraits::fit_caution).
void add_estimated_load_cautions(const std::vector<Recording>& recordings,
                                 const IdentificationResult& result,
                                 std::vector<std::string>& cautions) {
  std::vector<std::string> unmeasured;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    const RateGroup* g = recordings[k].group_of("velocity");
    if (g && !g->has("load")) unmeasured.push_back(std::to_string(k + 1));
  }
  const std::string where =
      unmeasured.empty()
          ? std::string("Beyond the measured load")
          : fmt::format("Recording{} {} {} no load channel", unmeasured.size() > 1 ? "s" : "",
                        fmt::join(unmeasured, ", "), unmeasured.size() > 1 ? "have" : "has");
  for (const Effect* effect : result.model.effects()) {
    if (!effect->traits().models_the_load || effect->traits().fit_caution.empty()) continue;
    std::vector<std::string> estimates;
    for (const ParameterSpec& spec : effect->parameters())
      for (const ParameterEstimate& e : result.parameters)
        if (e.name == spec.name)
          estimates.push_back(e.fixed
                                  ? fmt::format("{} = {:.4g} {} (fixed)", e.name, e.value, e.unit)
                                  : fmt::format("{} = {:.4g} +- {:.2g} {}", e.name, e.value,
                                                e.standard_error, e.unit));
    cautions.push_back(fmt::format("{}: {}", where,
                                   fmt::format(fmt::runtime(effect->traits().fit_caution),
                                               effect->name(), fmt::join(estimates, ", "))));
  }
}

// A channel whose second differences are its motion more than its noise (lib/numerics/
// noise_sigma.h: NoiseEstimate) is weighted by the third differences' estimate; said once each.
void add_motion_dominated_noise_cautions(const std::vector<Series>& data,
                                         std::vector<std::string>& cautions) {
  std::set<std::string> said;
  for (const Series& s : data) {
    const std::pair<const char*, const std::vector<double>*> channels[] = {
        {"velocity", &s.w}, {"current", &s.i},     {"load", &s.f},
        {"position", &s.x}, {"temp_motor", &s.tw}, {"temp_nut", &s.tn}};
    for (const auto& [name, y] : channels) {
      if (y->empty() || said.count(name)) continue;
      const NoiseEstimate n = sensor_noise(*y);
      if (!n.motion_dominated) continue;
      said.insert(name);
      cautions.push_back(fmt::format(
          "{}: its second differences are mostly the motion's curvature at this rate (noise "
          "{:.3g} from them, {:.3g} from third differences); the fit weights it by the second "
          "figure, and its misfit is not taken for the sensor's noise.",
          name, n.from_second, n.from_third));
    }
  }
}

namespace {

// Without a measured load the torque balance J omega' = K_t i - tau_screw(F) - tau_f holds for
// any common scale of K_t, J, the friction torques and the unmeasured load: the speed and position
// rows cannot tell the torque constant (only the nut's heating could, through the thermal
// parameters it trades with). Held at its start, with a note, when free and no recording has a
// load channel.
std::vector<int> hold_the_torque_scale(const EmaModel& start,
                                       const std::vector<Recording>& recordings,
                                       std::vector<int> free, IdentificationResult& result) {
  if (!start.models_the_load()) return free;
  for (const Recording& r : recordings)
    if (const RateGroup* g = r.group_of("velocity"); g && g->has("load")) return free;
  const auto it = std::find(free.begin(), free.end(), static_cast<int>(kTorqueConstant));
  if (it == free.end()) return free;
  const Parameter& p = start.parameters().all()[kTorqueConstant];
  result.warnings.push_back(fmt::format(
      "{} held at its start {:g} {}: without a measured load the torque balance holds for any "
      "common scale of the torque constant, the inertia, the friction and the unmeasured load, so "
      "the recordings fix only their ratios; fix it from the datasheet (--fix {}=VALUE), and the "
      "others are in its scale",
      p.name, p.value, p.unit, p.name));
  result.held_undetermined.push_back(p.name);
  free.erase(it);
  return free;
}

// An effect that acts only at the power flow's switch (power_flow_switch: crossed where tau_s
// omega changes sign with the load's torque, not at rest) is held, with a note, when the load
// back-drives it at fewer than 1 % of the samples (tau_s omega below -5 W, beyond the default
// switch): under a constant load that opposes the motion its width trades with the efficiency, and
// the fit wanders along that trade to its iteration limit.
std::vector<int> hold_an_unexercised_switch(const EmaModel& start, const std::vector<Series>& data,
                                            std::vector<int> free, IdentificationResult& result) {
  const auto& effects = start.effects();
  if (std::none_of(effects.begin(), effects.end(),
                   [](const Effect* e) { return e->traits().acts_at_the_power_flow_switch; }))
    return free;  // nothing to hold: the share below is not needed
  std::size_t back = 0, samples = 0;
  for (const Series& s : data)
    for (std::size_t k = 0; k < s.w.size(); ++k, ++samples) {
      const double theta = s.has_x ? s.x[k] / start.rod_per_radian() : 0.0;
      const double force = start.load_force(theta, s.w[k], s.f[k]);
      back += power_flow(start.rod_per_radian(), force, s.w[k], start.power_flow_width()) < -5.0;
    }
  const double share = samples > 0 ? static_cast<double>(back) / static_cast<double>(samples) : 0.0;
  if (share >= 0.01) return free;
  const ParameterSet& ps = start.parameters();
  for (const Effect* e : start.effects()) {
    if (!e->traits().acts_at_the_power_flow_switch) continue;
    for (const ParameterSpec& spec : e->parameters()) {
      const auto it = std::find(free.begin(), free.end(), static_cast<int>(ps.index(spec.name)));
      if (it == free.end()) continue;
      free.erase(it);
      result.held_undetermined.emplace_back(spec.name);
      result.warnings.push_back(fmt::format(
          "{} held at its start {:g} {}: the load back-drives the screw at {:.2f} % of the "
          "samples (fewer than 1 %), so {} is not exercised; record an aiding load (a spring "
          "returning) to fit it",
          spec.name, ps.value(spec.name), spec.unit, 100.0 * share, e->name()));
    }
  }
  return free;
}

IdentificationResult identify_once(const EmaModel& start, const std::vector<Recording>& recordings,
                                   const IdentificationOptions& options) {
  require_rotor_angle(start, recordings);
  const std::vector<Series> data = series_of(recordings, load_channel_for(start));
  require_varying_outputs(data);
  IdentificationResult result;
  result.model = start;
  const ParameterSet& ps = start.parameters();
  warn_unresolved_inputs(data, result.warnings);
  std::vector<int> free = hold_the_torque_scale(
      start, recordings, free_parameters(start, data, options, result.warnings), result);
  free = hold_an_unexercised_switch(start, data, std::move(free), result);
  free = hold_undetermined(start, data, free, options, result);
  auto problem_ptr = std::make_unique<EmaOutputError>(start, data, free, options);
  Eigen::VectorXd q0, lo, hi;
  start_and_bounds(start, data, free, q0, lo, hi, result.free_names);
  result.summary = solve_least_squares(*problem_ptr, q0, lo, hi, options.solver);
  if (result.summary.status == "Invalid_Start") {
    Eigen::VectorXd r;
    if (problem_ptr->residuals_of_every_row(q0, r))
      throw_if_a_residual_overflows(r, problem_ptr->row_info());
    throw_non_finite_prediction(data);
  }
  std::optional<SecondFit> again =
      refit_holding_what_the_fit_left_undetermined(start, data, free, options, result);
  if (again)
    free = again->free, problem_ptr = std::move(again->problem), lo = again->lo, hi = again->hi;
  EmaOutputError& problem = *problem_ptr;
  leave_out_outlying_rows(problem, lo, hi, options, result);
  const LeastSquaresSummary& s = result.summary;

  // Estimates, then flags in words.
  for (std::size_t j = 0; j < ps.size(); ++j) {
    const Parameter& p = ps.all()[j];
    const auto it = std::find(free.begin(), free.end(), static_cast<int>(j));
    if (it == free.end()) {
      result.parameters.push_back({p.name, p.unit, p.value, 0.0, p.value, true, {}});
      if (std::count(result.held_undetermined.begin(), result.held_undetermined.end(), p.name))
        result.parameters.back().flags.push_back(
            "held: the recording does not determine it (see the note)");
      continue;
    }
    result.parameters.push_back(
        estimate_of(p, static_cast<Eigen::Index>(it - free.begin()), free, ps, s, options));
    result.model.parameters().set_value(p.name, result.parameters.back().value);
  }
  identify_kinematic_play(recordings, options, result);
  flag_estimates_resting_on_the_noise_model(free, s, options.max_noise_share, result.parameters);
  flag_estimates_resting_on_few_rows(problem, free, s, options.max_few_rows_shift,
                                     result.parameters);
  flag_estimates_moving_with_the_left_out_rows(problem, lo, hi, options, free, result);
  warn_flattest_direction(s, result.free_names, result.warnings);
  Eigen::VectorXd r;
  problem.residuals_of_every_row(s.parameters, r);
  result.cost_every_row = 0.5 * r.squaredNorm();
  {
    const std::vector<int> left_out = problem.left_out_rows();
    problem.leave_out_rows({});
    result.objective_every_row =
        result.cost_every_row + problem.cost_term(s.parameters, nullptr, nullptr);
    problem.leave_out_rows(left_out);
  }
  result.rows = static_cast<int>(r.size());
  for (const auto& [name, yy] : problem.predictions(r))
    result.fit_percent[name] = fit_percent(yy.first, yy.second);
  result.noise_sigma = problem.channel_sigmas();
  FitUsability usability = assess_fit_usability(result);
  result.usable = usability.usable;
  result.undetermined = std::move(usability.undetermined);
  result.cautions = std::move(usability.cautions);
  add_motion_dominated_noise_cautions(data, result.cautions);
  add_estimated_load_cautions(recordings, result, result.cautions);
  return result;
}

}  // namespace

IdentificationResult identify_parameters(const EmaModel& start,
                                         const std::vector<Recording>& recordings,
                                         const IdentificationOptions& options) {
  IdentificationResult first = identify_once(start, recordings, options);
  // An unmeasured load that starts at 0 gives what scales it (the efficiency) no information at
  // the start, so hold_undetermined holds it: judged again from the load the first fit found.
  const auto held = [&](const IdentificationResult& r) {
    return static_cast<long>(r.held_undetermined.size()) -
           std::count(r.held_undetermined.begin(), r.held_undetermined.end(),
                      base_parameter_specs()[kTorqueConstant].name);
  };
  if (!start.models_the_load() || held(first) == 0 || !first.converged()) return first;
  return identify_once(first.model, recordings, options);
}

ModelFit evaluate_model_fit(const EmaModel& model, const std::vector<Recording>& recordings,
                            const std::vector<std::string>& parameters,
                            const IdentificationOptions& options, const EmaModel* weights_from) {
  const std::vector<Series> data = series_of(recordings, load_channel_for(model));
  const ParameterSet& ps = model.parameters();
  // 1. the nuisance: initial temperatures, from each recording's first thermal block (its mean
  // holds the sensor noise to sigma / sqrt(block); fitting them by Ipopt cost 4x the whole
  // comparison and moved the fit by less than the noise)
  Eigen::VectorXd temps(0), lo, hi;
  {
    std::vector<double> t;
    for (const Series& s : data)
      if (s.has_thermal) {
        const std::size_t B =
            std::min(s.tw.size(), thermal_block_length(s, options.thermal_step_s));
        double tw = 0, tn = 0;
        for (std::size_t k = 0; k < B; ++k)
          tw += s.tw[k] / static_cast<double>(B), tn += s.tn[k] / static_cast<double>(B);
        t.push_back(tw), t.push_back(tn);
      }
    temps = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
  }
  // 2. residuals and the Jacobian of the asked-for parameters and the nuisance
  std::vector<int> free;
  for (const std::string& p : parameters) free.push_back(static_cast<int>(ps.index(p)));
  const EmaOutputError problem(model, data, free, options, weights_from);
  ModelFit fit;
  Eigen::VectorXd q0;
  fit.columns.clear();
  start_and_bounds(model, data, free, q0, lo, hi, fit.columns);
  q0.tail(temps.size()) = temps;
  fit.nuisance_columns = static_cast<std::size_t>(temps.size());
  const bool ok =
      parameters.empty() ? problem.residuals(q0, fit.r) : problem.jacobian(q0, fit.r, fit.J);
  if (!ok || !fit.J.allFinite()) throw_non_finite_prediction(data);
  fit.rows = problem.row_info();
  EMADIAG_CHECK(fit.rows.size() == static_cast<std::size_t>(fit.r.size()), "one row per residual");
  throw_if_a_residual_overflows(fit.r, fit.rows);
  fit.cost = 0.5 * fit.r.squaredNorm();
  fit.channels = problem.predictions(fit.r);  // from the residuals just computed
  fit.sigma = problem.channel_sigmas();
  return fit;
}

}  // namespace emadiag

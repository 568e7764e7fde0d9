#pragma once
// The residual rows of output-error identification (estimation/ema_identification.h): the
// weighted one-step (or multiple-shooting) speed and position rows, the thermal block rows and the
// input-noise cost term, as a LeastSquaresProblem. Where each part is computed:
//   one_step_rows.cpp      the mechanical rows (RK4 of the shaft; four segments in lanes)
//   thermal_rows.cpp       the temperatures' block rows (losses at the measured speed and load)
//   input_noise_term.cpp   the errors-in-variables compensation of the inputs' noise
//   ema_output_error.cpp   the row layout, the outlying rows, predictions and row information
// Internal to the estimation layer.
#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "estimation/ema_identification.h"
#include "estimation/identification_series.h"
#include "estimation/least_squares.h"
#include "estimation/model_fit.h"
#include "estimation/step_inputs.h"
#include "lib/model/ema_model.h"
#include "lib/numerics/noise_sigma.h"

namespace emadiag::detail {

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

}  // namespace emadiag::detail

#pragma once
// The model against a recording, row by row: the identification's weighted residuals (one-step
// speed and position predictions from the measured state, thermal blocks; ema_identification.h)
// at the model's parameter values, their Jacobian with respect to chosen parameters, and what the
// actuator was doing at each row. The workbench's compare and explain are built on it.
//
// The initial temperatures of each recording are nuisance parameters: they are fitted first (all
// model parameters held), so a model is judged on its physics, not on a guessed start.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/ema_identification.h"

namespace emadiag {

/// The operating point of one residual row (SI).
struct ResidualRow {
  std::string channel;  ///< velocity, position, temp_motor, temp_nut
  std::size_t recording = 0;
  double time_s = 0, speed = 0, acceleration = 0, load = 0, current = 0, temp_nut = 0, position = 0;
};

struct ModelFit {
  Eigen::VectorXd r;                 ///< weighted residuals (model - measured) / sigma
  Eigen::MatrixXd J;                 ///< d r / d columns (when columns were asked for)
  std::vector<std::string> columns;  ///< model parameters, then the nuisance initial temperatures
  std::size_t nuisance_columns = 0;  ///< how many of the last columns are nuisance
  std::vector<ResidualRow> rows;     ///< one per entry of r
  double cost = 0;                   ///< 1/2 |r|^2
  /// Per channel: measured and modelled values (unweighted, SI), in row order.
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> channels;
  std::map<std::string, double> sigma;  ///< the weights' sigma per channel
};

/// Evaluates `model` on `recordings`; J holds the columns of `parameters` (model parameter names;
/// empty: no Jacobian except the nuisance). InputError naming a missing channel or parameter.
/// The one-step speed rows are weighted by sigma_e^2 = 2 sigma_w^2 + (h K_t sigma_i / J)^2 with
/// the K_t and J of `weights_from` (default: `model`). Row-by-row comparisons of two fits (a
/// refit's cost drop on some rows) need one weighting: the refits' start model's, as identification
/// weighs them; at 1 kHz a refitted J moved the weights of every speed row by 20 %.
ModelFit evaluate_model_fit(const EmaModel& model, const std::vector<Recording>& recordings,
                            const std::vector<std::string>& parameters,
                            const IdentificationOptions& options = {},
                            const EmaModel* weights_from = nullptr);
/// The same on recordings prepared once (estimation/prepared_recordings.h).
ModelFit evaluate_model_fit(const EmaModel& model, const PreparedRecordings& prepared,
                            const std::vector<std::string>& parameters,
                            const IdentificationOptions& options = {},
                            const EmaModel* weights_from = nullptr);

}  // namespace emadiag

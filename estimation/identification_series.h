#pragma once
// The recordings as identification reads them: per recording the speed group's channels as
// plain vectors at one sample period, with the inputs' noise levels; and the checks on them
// that come before any fit (channels present, outputs that vary, input steps the samples
// resolve). Internal to the estimation layer (namespace detail).
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "estimation/model_fit.h"
#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag::detail {

/// One recording's speed rate group: velocity w [rad/s], position x [m], current i [A], load f
/// [N], winding and nut temperatures tw, tn [K]; h the sample period [s].
struct Series {
  std::vector<double> w, x, i, f, tw, tn;
  double h = 0;
  bool has_x = false, has_thermal = false;
  double sigma_i = 0, sigma_f = 0;  // the inputs' noise (noise_sigma), used by weights and checks
};

/// Whether the recordings must hold the load: not when the model estimates it (unmeasured_load).
enum class LoadChannel { kRequired, kOptional };
LoadChannel load_channel_for(const EmaModel& model);

/// InputError naming recording `index` (from 0) when its speed's rate group has no load.
void require_load(const Recording& rec, std::size_t index);
/// Recording `index` (for messages) as a Series; InputError naming the channel it lacks.
Series series_of(const Recording& rec, std::size_t index, LoadChannel load);
/// Every recording; InputError when there is none.
std::vector<Series> series_of(const std::vector<Recording>& recordings, LoadChannel load);

/// A measured sample so far from the model (a corrupt value: a stray exponent) that its weighted
/// residual's square overflows the cost: InputError naming the first such row, by channel and
/// time.
void throw_if_a_residual_overflows(const Eigen::VectorXd& r, const std::vector<ResidualRow>& rows);
/// The model overflowed on these recordings' inputs (a solver's start, or a fit's evaluation):
/// InputError with the inputs' largest magnitudes.
[[noreturn]] void throw_non_finite_prediction(const std::vector<Series>& data);

/// Samples per thermal block (the thermal model's step and its averaging window).
std::size_t thermal_block_length(const Series& s, double thermal_step_s);

/// The steps where the current or the load jumps within one sample, as sample indices k (the
/// jump lies between samples k and k + 1), per recording, in increasing order.
std::vector<std::vector<std::size_t>> unresolved_steps(const std::vector<Series>& data);
/// A warning per recording with more such steps than a smooth recording has.
void warn_unresolved_inputs(const std::vector<Series>& data, std::vector<std::string>& warnings);
/// InputError for a measured output that never changes (a stuck or dead sensor).
void require_varying_outputs(const std::vector<Series>& data);

}  // namespace emadiag::detail

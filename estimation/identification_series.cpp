#include "estimation/identification_series.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "estimation/ema_identification.h"
#include "estimation/prepared_recordings.h"
#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/noise_sigma.h"

namespace emadiag::detail {

LoadChannel load_channel_for(const EmaModel& model) {
  return model.models_the_load() ? LoadChannel::kOptional : LoadChannel::kRequired;
}

namespace {

// The catalog's effects that estimate the load, for the message that offers them.
std::string effects_that_model_the_load() {
  std::vector<std::string_view> names;
  for (const Effect* e : effects_catalog())
    if (e->traits().models_the_load) names.push_back(e->name());
  return fmt::format("{}", fmt::join(names, " or "));
}

}  // namespace

void require_load(const Recording& rec, std::size_t index) {
  const RateGroup* g = rec.group_of("velocity");
  if (!g || !g->has("load"))
    throw InputError(fmt::format(
        "recording {}: identification needs channel 'load' (with velocity and current in one "
        "rate group). Without a load cell give the load as a constant (`# load_N: VALUE` in the "
        "recording, or `emadiag import --constant`), or estimate it with the model: identify "
        "--add {} (doc/your-data.md)",
        index + 1, effects_that_model_the_load()));
}

Series series_of(const Recording& rec, std::size_t index, LoadChannel load) {
  const RateGroup* g = rec.group_of("velocity");
  for (const char* c : {"velocity", "current"})
    if (!g || !g->has(c))
      throw InputError(fmt::format(
          "recording {}: identification needs channel '{}' (with velocity, current, load "
          "in one rate group)",
          index + 1, c));
  if (load == LoadChannel::kRequired) require_load(rec, index);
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

namespace {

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

}  // namespace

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

std::vector<Series> series_of(const std::vector<Recording>& recordings, LoadChannel load) {
  if (recordings.empty()) throw InputError("identification needs at least one recording");
  std::vector<Series> data;
  for (std::size_t k = 0; k < recordings.size(); ++k)
    data.push_back(series_of(recordings[k], k, load));
  return data;
}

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

}  // namespace emadiag::detail

namespace emadiag {

using detail::LoadChannel;
using detail::Series;

std::vector<std::vector<double>> unresolved_input_times(const std::vector<Recording>& recordings) {
  return PreparedRecordings(recordings).unresolved_input_times();
}

std::vector<std::string> input_resolution_warnings(const std::vector<Recording>& recordings) {
  return PreparedRecordings(recordings).input_resolution_warnings();
}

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

}  // namespace emadiag

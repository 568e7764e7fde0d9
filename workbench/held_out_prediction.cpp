#include "workbench/held_out_prediction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimation/model_fit.h"
#include "lib/error.h"

namespace emadiag {
namespace {

double duration_of(const Recording& r) {
  double d = std::numeric_limits<double>::infinity();
  for (const RateGroup& g : r.groups) d = std::min(d, g.duration_s());
  return d;
}

double start_of(const Recording& r) {
  double t = -std::numeric_limits<double>::infinity();
  for (const RateGroup& g : r.groups) t = std::max(t, g.start_time_s());
  return t;
}

// The squared prediction errors of `model` on `spans`, per channel [SI^2], leaving out the
// rows within `window_s` of a step whose input jumps within a sample (its unresolved input
// times).
std::vector<double> prediction_errors(const EmaModel& model, const PreparedRecordings& spans,
                                      const std::vector<std::string>& channels,
                                      const IdentificationOptions& fit, double horizon_s,
                                      double window_s) {
  const std::vector<std::vector<double>>& unresolved = spans.unresolved_input_times();
  IdentificationOptions o = fit;
  o.segment_s = horizon_s;
  const ModelFit f = evaluate_model_fit(model, spans, {}, o);
  std::vector<double> out;
  for (const std::string& c : channels) {
    const auto& [y, yhat] = f.channels.at(c);
    double e = 0;
    std::size_t k = 0;
    for (const ResidualRow& row : f.rows) {
      if (row.channel != c) continue;
      const std::vector<double>& t = unresolved[row.recording];
      const auto near = std::lower_bound(t.begin(), t.end(), row.time_s - window_s);
      if (near == t.end() || *near > row.time_s + window_s)
        e += (y[k] - yhat[k]) * (y[k] - yhat[k]);
      ++k;
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace

double HeldOutFold::gain() const {
  EMADIAG_CHECK(!error_with.empty() && error_with.size() == error_without.size(),
                "a fold's errors per channel");
  double ratio = 0;
  for (std::size_t c = 0; c < error_with.size(); ++c)
    ratio += error_without[c] > 0 ? error_with[c] / error_without[c] : 1.0;
  return 1.0 - ratio / static_cast<double>(error_with.size());
}

bool HeldOutPrediction::improves(double min_gain) const {
  return is_usable() && gain() > min_gain;
}

double HeldOutPrediction::gain() const {
  if (!is_usable()) return NAN;
  std::vector<double> g;
  for (const HeldOutFold& f : folds) g.push_back(f.gain());
  std::sort(g.begin(), g.end());
  const std::size_t n = g.size();
  return n % 2 ? g[n / 2] : 0.5 * (g[n / 2 - 1] + g[n / 2]);
}

HeldOutPrediction held_out_prediction(const EmaModel& without,
                                      const IdentificationOptions* fit_without,
                                      const EmaModel& with, const IdentificationOptions& fit_with,
                                      const std::vector<Recording>& recordings,
                                      const std::vector<std::string>& channels,
                                      const HeldOutOptions& o) {
  EMADIAG_CHECK(o.folds >= 2 && o.horizon_s >= 0, "at least two folds and a horizon >= 0");
  HeldOutPrediction out;
  if (recordings.empty()) return out;
  for (const std::string& c : channels)
    if (std::all_of(recordings.begin(), recordings.end(),
                    [&](const Recording& r) { return r.has(c); }))
      out.channels.push_back(c);
  double shortest = std::numeric_limits<double>::infinity();
  for (const Recording& r : recordings) shortest = std::min(shortest, duration_of(r));
  if (out.channels.empty() || shortest / o.folds < o.min_span_s) return out;
  const int folds = o.folds;
  for (int k = 0; k < folds; ++k) {
    std::vector<Recording> train, test;
    HeldOutFold fold;
    for (const Recording& r : recordings) {
      const double t0 = start_of(r), span = duration_of(r) / folds;
      for (int j = 0; j < folds; ++j)
        (j == k ? test : train).push_back(time_span(r, t0 + j * span, t0 + (j + 1) * span));
      if (&r == &recordings.front()) fold.from_s = k * span, fold.to_s = (k + 1) * span;
    }
    const PreparedRecordings training(train), testing(test);
    const EmaModel a =
        fit_without ? identify_parameters(without, training, *fit_without).model : without;
    const EmaModel b = identify_parameters(with, training, fit_with).model;
    // the speed's sample period, the one-step rows' step (not a slower temperature group's)
    const double window_s = std::max(o.horizon_s, 1.5 * testing.speed_sample_period_s(0));
    fold.error_without =
        prediction_errors(a, testing, out.channels, fit_with, o.horizon_s, window_s);
    fold.error_with = prediction_errors(b, testing, out.channels, fit_with, o.horizon_s, window_s);
    out.folds.push_back(std::move(fold));
  }
  return out;
}

}  // namespace emadiag

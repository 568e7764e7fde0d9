#include "workbench/compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "estimation/kinematic_parity.h"
#include "lib/channels.h"
#include "lib/error.h"
#include "lib/units.h"

namespace emadiag {
namespace {

constexpr double kBand99 = 2.5758;

double rmse_of(const std::vector<double>& y, const std::vector<double>& yhat) {
  double e = 0;
  for (std::size_t k = 0; k < y.size(); ++k) e += (y[k] - yhat[k]) * (y[k] - yhat[k]);
  return std::sqrt(e / static_cast<double>(std::max<std::size_t>(1, y.size())));
}

std::vector<double> standardized(std::vector<double> x) {
  double m = 0, s = 0;
  for (double v : x) m += v / static_cast<double>(x.size());
  for (double v : x) s += (v - m) * (v - m);
  s = std::sqrt(s / static_cast<double>(std::max<std::size_t>(1, x.size())));
  for (double& v : x) v = s > 0 ? (v - m) / s : 0.0;
  return x;
}

/// Cross-correlation of standardized a and b at lags -M..M: mean of a[k] b[k - lag].
std::vector<double> cross_correlation(const std::vector<double>& a, const std::vector<double>& b,
                                      int M) {
  const auto sa = standardized(a), sb = standardized(b);
  const auto n = static_cast<long>(sa.size());
  std::vector<double> out;
  for (long lag = -M; lag <= M; ++lag) {
    double s = 0;
    for (long k = std::max(0L, lag); k < std::min(n, n + lag); ++k) s += sa[k] * sb[k - lag];
    out.push_back(s / static_cast<double>(n));
  }
  return out;
}

std::string describe(const std::vector<const ResidualRow*>& rows) {
  double wmin = INFINITY, wmax = -INFINITY, fmean = 0, amax = 0;
  for (const ResidualRow* r : rows) {
    wmin = std::min(wmin, r->speed), wmax = std::max(wmax, r->speed);
    fmean += r->load / static_cast<double>(rows.size());
    amax = std::max(amax, std::abs(r->acceleration));
  }
  std::string s = fmt::format("speed {:.0f} to {:.0f} rad/s", wmin, wmax);
  if (wmin < 0 && wmax > 0) s += " (a reversal)";
  s += fmt::format(", load {:.0f} N on average, |acceleration| up to {:.0f} rad/s^2", fmean, amax);
  return s;
}

void add_bins(std::vector<RegimeBin>& out, const std::string& regime,
              const std::vector<std::string>& names,
              const std::vector<std::pair<double, int>>& rows_bin) {
  std::vector<RegimeBin> bins(names.size());
  for (std::size_t b = 0; b < names.size(); ++b) bins[b].regime = regime, bins[b].bin = names[b];
  for (const auto& [r, b] : rows_bin) {
    if (b < 0) continue;
    RegimeBin& x = bins[static_cast<std::size_t>(b)];
    x.rows++, x.mean += r, x.rms += r * r;
  }
  for (RegimeBin& x : bins) {
    if (x.rows == 0) continue;
    x.mean /= static_cast<double>(x.rows);
    x.rms = std::sqrt(x.rms / static_cast<double>(x.rows));
    out.push_back(x);
  }
}

/// Tertile index of v among `sorted` values (0, 1, 2).
int tertile(double v, const std::vector<double>& sorted) {
  const double a = sorted[sorted.size() / 3], b = sorted[2 * sorted.size() / 3];
  return v < a ? 0 : v < b ? 1 : 2;
}

std::vector<RegimeBin> regimes(const ModelFit& fit) {
  std::vector<std::pair<const ResidualRow*, double>> v;
  for (std::size_t k = 0; k < fit.rows.size(); ++k)
    if (fit.rows[k].channel == "velocity")
      v.emplace_back(&fit.rows[k], fit.r[static_cast<Eigen::Index>(k)]);
  std::vector<RegimeBin> out;
  if (v.empty()) return out;
  double wmax = 0;
  std::vector<double> acc, load, temp, pos;
  for (const auto& [row, r] : v) {
    wmax = std::max(wmax, std::abs(row->speed));
    acc.push_back(std::abs(row->acceleration)), load.push_back(std::abs(row->load));
    temp.push_back(row->temp_nut), pos.push_back(row->position);
  }
  for (auto* s : {&acc, &load, &temp, &pos}) std::sort(s->begin(), s->end());
  const auto bins = [&](const std::string& regime, const std::vector<std::string>& names,
                        auto&& which) {
    std::vector<std::pair<double, int>> rb;
    for (const auto& [row, r] : v) rb.emplace_back(r, which(*row));
    add_bins(out, regime, names, rb);
  };
  bins("speed sign", {"extending (omega > 0)", "retracting (omega < 0)"},
       [](const ResidualRow& r) { return r.speed >= 0 ? 0 : 1; });
  bins("speed reversal", {"near a reversal (|omega| < 10 % of max)", "away from reversals"},
       [&](const ResidualRow& r) { return std::abs(r.speed) < 0.1 * wmax ? 0 : 1; });
  bins("acceleration", {"low |omega'|", "middle |omega'|", "high |omega'|"},
       [&](const ResidualRow& r) { return tertile(std::abs(r.acceleration), acc); });
  bins("load sign", {"load opposing extension (F > 0)", "load aiding extension (F < 0)"},
       [](const ResidualRow& r) { return r.load >= 0 ? 0 : 1; });
  bins("load magnitude", {"low |F|", "middle |F|", "high |F|"},
       [&](const ResidualRow& r) { return tertile(std::abs(r.load), load); });
  if (std::isfinite(temp.front()))
    bins("nut temperature", {"coolest third", "middle third", "warmest third"},
         [&](const ResidualRow& r) { return tertile(r.temp_nut, temp); });
  if (std::isfinite(pos.front()))
    bins("position", {"retracted third", "middle of the stroke", "extended third"},
         [&](const ResidualRow& r) { return tertile(r.position, pos); });
  return out;
}

// One channel's fit, RMSE, whiteness and cross-correlation with the inputs; r normalized.
ChannelComparison channel_comparison(const std::string& name, const std::string& unit,
                                     const std::pair<std::vector<double>, std::vector<double>>& yy,
                                     const std::vector<double>& r,
                                     const std::vector<double>& current,
                                     const std::vector<double>& load, int max_lag) {
  ChannelComparison ch;
  ch.channel = name;
  ch.unit = unit;
  ch.fit_percent = fit_percent(yy.first, yy.second);
  ch.rmse = rmse_of(yy.first, yy.second);
  const int M = std::min<int>(max_lag, static_cast<int>(r.size()) / 4);
  ch.autocorrelation = autocorrelation(r, M);
  ch.cross_correlation["current"] = cross_correlation(r, current, M);
  ch.cross_correlation["load"] = cross_correlation(r, load, M);
  ch.band = kBand99 / std::sqrt(static_cast<double>(std::max<std::size_t>(1, r.size())));
  int outside = 0;
  for (int lag = 1; lag <= M; ++lag)
    outside += std::abs(ch.autocorrelation[static_cast<std::size_t>(lag)]) > ch.band;
  ch.outside_fraction = M > 0 ? static_cast<double>(outside) / M : 0.0;
  ch.white = ch.outside_fraction <= 0.05;
  return ch;
}

// The kinematic parity through the model's own play (none without backlash).
ChannelComparison kinematic_comparison(const EmaModel& model,
                                       const std::vector<Recording>& recordings,
                                       const CompareOptions& o,
                                       std::pair<std::vector<double>, std::vector<double>>& yy) {
  const KinematicParity p = kinematic_parity_of(model, recordings, false);
  std::vector<double> r, current, load;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    const auto& [y, yhat] = p.position[k];
    const RateGroup* g = recordings[k].group_of("velocity");
    const std::vector<double> none(y.size(), 0.0);
    const std::vector<double>& i = g->has("current") ? g->channel("current").samples : none;
    const std::vector<double>& f = g->has("load") ? g->channel("load").samples : none;
    for (std::size_t j = 0; j < y.size(); ++j) {
      yy.first.push_back(y[j]), yy.second.push_back(yhat[j]);
      r.push_back((y[j] - yhat[j]) / p.sigma_m);
      current.push_back(i[j]), load.push_back(f[j]);
    }
  }
  return channel_comparison("kinematic_parity", "m", yy, r, current, load, o.max_lag);
}

// The speed's and position's fits over the prediction horizon (CompareOptions::horizon_s).
void add_horizon_fits(const EmaModel& model, const PreparedRecordings& prepared,
                      const CompareOptions& o, Comparison& c) {
  IdentificationOptions segments = o.identification;
  segments.segment_s = o.horizon_s;
  const ModelFit h = evaluate_model_fit(model, prepared, {}, segments);
  for (ChannelComparison& ch : c.channels) {
    const auto it = h.channels.find(ch.channel);
    if (it == h.channels.end() || it->second.first.empty() ||
        (ch.channel != "velocity" && ch.channel != "position"))
      continue;
    ch.horizon_fit_percent = fit_percent(it->second.first, it->second.second);
    ch.horizon_rmse = rmse_of(it->second.first, it->second.second);
    c.horizon_s = o.horizon_s;
  }
}

}  // namespace

std::vector<double> autocorrelation(const std::vector<double>& x, int max_lag) {
  const auto s = standardized(x);
  const auto n = s.size();
  std::vector<double> out;
  for (int lag = 0; lag <= max_lag; ++lag) {
    double a = 0;
    for (std::size_t k = static_cast<std::size_t>(lag); k < n; ++k)
      a += s[k] * s[k - static_cast<std::size_t>(lag)];
    out.push_back(a / static_cast<double>(n));
  }
  return out;
}

Comparison compare_model(const EmaModel& model, const std::vector<Recording>& recordings,
                         const CompareOptions& o) {
  return compare_model(model, PreparedRecordings(recordings), o);
}

Comparison compare_model(const EmaModel& model, const PreparedRecordings& prepared,
                         const CompareOptions& o) {
  const std::vector<Recording>& recordings = prepared.recordings();
  require_rotor_angle(model, recordings);
  Comparison c;
  c.fit = evaluate_model_fit(model, prepared, {}, o.identification);
  const ModelFit& f = c.fit;
  double fits = 0;
  int defined = 0;
  for (const auto& [name, yy] : f.channels) {
    std::vector<double> r, current, load;
    for (std::size_t k = 0; k < f.rows.size(); ++k)
      if (f.rows[k].channel == name) {
        r.push_back(f.r[static_cast<Eigen::Index>(k)]);
        current.push_back(f.rows[k].current), load.push_back(f.rows[k].load);
      }
    c.channels.push_back(channel_comparison(
        name, std::string(si_unit(find_canonical_channel(name)->dimension).suffix), yy, r, current,
        load, o.max_lag));
    if (std::isfinite(c.channels.back().fit_percent))
      fits += c.channels.back().fit_percent, ++defined;
  }
  if (o.horizon_s > 0 && o.identification.segment_s == 0) add_horizon_fits(model, prepared, o, c);
  if (has_kinematic_parity(recordings))
    c.kinematic = kinematic_comparison(model, recordings, o, c.kinematic_position);
  c.overall_fit_percent = defined > 0 ? fits / defined : NAN;
  c.regimes = regimes(f);
  // windows over time (speed rows)
  std::map<std::pair<std::size_t, long>, std::vector<std::size_t>> windows;
  for (std::size_t k = 0; k < f.rows.size(); ++k)
    if (f.rows[k].channel == "velocity")
      windows[{f.rows[k].recording, static_cast<long>(std::floor(f.rows[k].time_s / o.window_s))}]
          .push_back(k);
  for (const auto& [key, ks] : windows) {
    double ss = 0;
    std::vector<const ResidualRow*> rows;
    for (std::size_t k : ks)
      ss += f.r[static_cast<Eigen::Index>(k)] * f.r[static_cast<Eigen::Index>(k)],
          rows.push_back(&f.rows[k]);
    c.over_time.push_back({key.first, static_cast<double>(key.second) * o.window_s,
                           static_cast<double>(key.second + 1) * o.window_s,
                           std::sqrt(ss / static_cast<double>(ks.size())), describe(rows)});
  }
  c.worst = c.over_time;
  std::sort(c.worst.begin(), c.worst.end(),
            [](const ResidualWindow& a, const ResidualWindow& b) { return a.rms > b.rms; });
  if (c.worst.size() > static_cast<std::size_t>(o.worst_windows))
    c.worst.resize(static_cast<std::size_t>(o.worst_windows));
  return c;
}

}  // namespace emadiag

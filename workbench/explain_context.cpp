#include "workbench/explain_context.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "lib/model/effects_catalog.h"
#include "lib/numerics/noise_sigma.h"

namespace emadiag::explain_steps {

bool confirmed_by_refit(const CandidateEffect& c, const ExplainOptions& o) {
  return c.refitted && c.delta_bic > o.min_delta_bic &&
         c.explained_fraction >= o.min_explained_fraction;
}

bool confirmed_on_resolved_rows(const CandidateEffect& c, const ExplainOptions& o) {
  return confirmed_by_refit(c, o) && c.delta_bic_resolved > o.min_delta_bic;
}

double cost_drop_on(const std::vector<Eigen::Index>& rows, const ModelFit& a, const ModelFit& b) {
  double drop = 0;
  for (Eigen::Index i : rows) drop += 0.5 * (a.r[i] * a.r[i] - b.r[i] * b.r[i]);
  return drop;
}

double canonical_correlation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(a.transpose() * b).singularValues()(0);
}

std::vector<std::string> base_columns(const EmaModel& m, const ModelFit& f,
                                      const std::vector<std::string>& held) {
  std::vector<std::string> out;
  const bool thermal = f.sigma.count("temp_nut") > 0, position = f.sigma.count("position") > 0;
  for (const Parameter& p : m.parameters().all()) {
    if (p.is_shape() && !p.spec.fitted_by_identification) continue;
    if (std::count(held.begin(), held.end(), p.name)) continue;
    if (!position && p.name == "screw_lead_m") continue;
    if (!thermal && p.is_thermal()) continue;
    out.push_back(p.name);
  }
  return out;
}

std::vector<std::pair<const ParameterSpec*, double>> shape_values(
    const Effect& e, const std::vector<double>& shape) {
  std::vector<std::pair<const ParameterSpec*, double>> out;
  for (const ParameterSpec& s : e.parameters())
    if (s.is_shape() && out.size() < shape.size()) out.emplace_back(&s, shape[out.size()]);
  return out;
}

EmaModel with_shape(const EmaModel& m, const Effect& e, const std::vector<double>& shape) {
  EmaModel out = m;
  out.add_effect(std::string(e.name()));
  for (const auto& [s, v] : shape_values(e, shape))
    out.parameters().set_value(std::string(s->name), v);
  return out;
}

EmaModel with_absent(const EmaModel& m, const Effect& e, const std::vector<double>& shape) {
  EmaModel out = with_shape(m, e, shape);
  for (const ParameterSpec& s : e.parameters()) {
    if (s.is_shape()) continue;
    const std::string name(s.name);
    if (!s.absent_at.empty())
      out.parameters().set_value(name, m.parameter(s.absent_at));
    else
      out.parameters().set_value(name, s.absent_value);
  }
  return out;
}

const Effect* load_effect_of(const EmaModel& m) {
  for (const Effect* e : m.effects())
    if (e->traits().models_the_load) return e;
  return nullptr;
}

std::vector<std::vector<double>> shape_grid(const Effect& e) {
  std::vector<std::vector<double>> grid{{}};
  for (const ParameterSpec& s : e.parameters()) {
    if (!s.is_shape()) continue;
    const std::vector<double> values =
        s.refit_grid.empty() ? std::vector<double>{s.default_value}
                             : std::vector<double>(s.refit_grid.begin(), s.refit_grid.end());
    std::vector<std::vector<double>> next;
    for (const std::vector<double>& head : grid)
      for (double v : values) {
        next.push_back(head);
        next.back().push_back(v);
      }
    grid = std::move(next);
  }
  return grid;
}

std::vector<std::string> free_of(const Effect& e) {
  std::vector<std::string> out;
  for (const ParameterSpec& s : e.parameters())
    if (!s.is_shape()) out.emplace_back(s.name);
  return out;
}

std::vector<std::string> refitted_of(const Effect& e) {
  std::vector<std::string> out;
  for (const ParameterSpec& s : e.parameters())
    if (!s.is_shape() || s.fitted_by_identification) out.emplace_back(s.name);
  return out;
}

const std::vector<std::string>& refit_group(ParameterDomain d) {
  static const std::vector<std::string> mechanical =
      parameters_refitted_with(ParameterDomain::mechanical);
  static const std::vector<std::string> thermal =
      parameters_refitted_with(ParameterDomain::thermal);
  return d == ParameterDomain::thermal ? thermal : mechanical;
}

ParameterDomain domain_of(const std::string& effect) {
  return domain_of(find_effect(effect));
}

const std::vector<std::string>& refit_group(const std::string& effect) {
  return refit_group(domain_of(effect));
}

const std::vector<std::string>& kMechanicalGroup = refit_group(ParameterDomain::mechanical);

const std::vector<std::string>& kThermalGroup = refit_group(ParameterDomain::thermal);

IdentificationOptions refit_options(const ExplainOptions& x, const EmaModel& m,
                                    const std::vector<std::string>& group,
                                    const std::vector<std::string>& own) {
  IdentificationOptions o = x.identification;
  o.compensate_input_noise = x.compensated_refits && o.compensate_input_noise;
  o.outlier_sigma = 0.0;
  o.hold_undetermined = false;  // the same parameters in the fits with and without a candidate
  // An estimated load (unmeasured_load) trades with the mechanics as the measured one cannot, and
  // the base model's structural options (the power flow's switch) with a friction effect near
  // the reversals: they are refitted with them.
  std::vector<std::string> load;
  if (&group == &kMechanicalGroup)
    for (const Effect* e : m.effects())
      for (const ParameterSpec& p : e->parameters())
        if (e->traits().models_the_load ||
            (e->traits().shapes_the_base_model && p.fitted_by_identification))
          load.emplace_back(p.name);
  for (const Parameter& p : m.parameters().all())
    if (!std::count(group.begin(), group.end(), p.name) &&
        !std::count(own.begin(), own.end(), p.name) &&
        !std::count(load.begin(), load.end(), p.name))
      o.fixed.push_back(p.name);
  return o;
}

double lag1(const ModelFit& f) {
  std::vector<double> r;
  for (std::size_t k = 0; k < f.rows.size(); ++k)
    if (f.rows[k].channel == "velocity") r.push_back(f.r[static_cast<Eigen::Index>(k)]);
  if (r.size() < 3) return 0.0;
  return autocorrelation(r, 1)[1];
}

std::vector<ChannelExcess> channel_excess(const ModelFit& f) {
  std::map<std::string, std::pair<double, double>> cost_n;
  std::map<std::pair<std::string, long>, std::pair<double, double>> windows;
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const double r = f.r[static_cast<Eigen::Index>(k)];
    auto& c = cost_n[f.rows[k].channel];
    c.first += r * r, c.second += 1;
    auto& w = windows[{f.rows[k].channel, static_cast<long>(f.rows[k].time_s) +
                                              100000L * static_cast<long>(f.rows[k].recording)}];
    w.first += r, w.second += 1;
  }
  std::vector<ChannelExcess> out;
  for (const auto& [ch, c] : cost_n) {
    double trend = 0;
    for (const auto& [key, w] : windows)
      if (key.first == ch) trend += w.first * w.first / w.second;
    const double excess = std::max(0.0, c.first - c.second);
    out.push_back({ch, excess, excess > 0 ? std::min(1.0, trend / c.first) : 0.0});
  }
  return out;
}

double rmse_of(const Comparison& c, const std::string& channel) {
  for (const ChannelComparison& ch : c.channels)
    if (ch.channel == channel) return ch.rmse;
  return 0.0;
}

double sample_noise(const std::vector<Recording>& recordings, const std::string& channel) {
  double sigma = 0;
  for (const Recording& r : recordings)
    if (r.has(channel)) sigma = std::max(sigma, noise_sigma(r.channel(channel).samples));
  return sigma;
}

double slowest_speed_rate(const std::vector<Recording>& recordings) {
  double rate = INFINITY;
  for (const Recording& r : recordings)
    if (const RateGroup* g = r.group_of("velocity")) rate = std::min(rate, g->sample_rate_hz());
  return rate;
}

double delta_bic_of(const Context& x, double drop, int dof) {
  return 2.0 * x.f * std::max(0.0, drop) - dof * std::log(std::max(2.0, x.f * x.n));
}

}  // namespace emadiag::explain_steps

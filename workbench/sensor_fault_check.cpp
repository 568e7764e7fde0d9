#include "workbench/sensor_fault_check.h"

#include <algorithm>
#include <cmath>

#include "lib/numerics/orthonormal_columns.h"
#include "workbench/explain_context.h"
#include "workbench/refit_confirmation.h"

namespace emadiag::explain_steps {

namespace {

Eigen::VectorXd fault_column(const ModelFit& f, const std::string& channel, double onset,
                             bool ramp) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(f.r.size());
  for (std::size_t k = 0; k < f.rows.size(); ++k)
    if (f.rows[k].channel == channel && f.rows[k].time_s >= onset)
      a[static_cast<Eigen::Index>(k)] = ramp ? f.rows[k].time_s - onset : 1.0;
  return a;
}

// The fault column's least-squares coefficient on f's weighted residual and its cost drop, with
// f's columns (orthonormal basis Q) refitted alongside.
std::pair<double, double> fault_coefficient(const ModelFit& f, const Eigen::MatrixXd& Q,
                                            Eigen::VectorXd a) {
  if (Q.cols() > 0) a -= Q * (Q.transpose() * a);
  const double aa = a.squaredNorm(), ar = a.dot(f.r);
  return aa > 0 ? std::pair{ar / aa, 0.5 * ar * ar / aa} : std::pair{0.0, 0.0};
}

// `model` is the start of every refit, `refitted` the group's refit without the fault.
SensorFaultFit sensor_fault_fit(const EmaModel& model, const EmaModel& refitted,
                                const PreparedRecordings& prepared,
                                const IdentificationOptions& group_options,
                                const std::vector<std::string>& group, const std::string& channel) {
  const ModelFit f = evaluate_model_fit(refitted, prepared, group, group_options);
  const Eigen::MatrixXd Q = orthonormal_columns(f.J);
  double t0 = INFINITY, t1 = -INFINITY;
  for (const ResidualRow& row : f.rows)
    if (row.channel == channel) t0 = std::min(t0, row.time_s), t1 = std::max(t1, row.time_s);
  SensorFaultFit best;
  if (!(t1 > t0)) return best;
  for (int j = 0; j < 40; ++j)
    for (const bool ramp : {false, true}) {
      const double onset = t0 + (t1 - t0) * j / 40.0;
      const double gain = fault_coefficient(f, Q, fault_column(f, channel, onset, ramp)).second;
      if (gain > best.gain) best = {onset, ramp, gain};
    }
  // r = (model - measured) / s on this channel's rows (s the rows' own weight, which is not the
  // sample's sigma when a row is a window mean): measured + c s a(t) takes c a out of r
  double dr = 0, rr = 0;
  {
    const auto& [measured, modelled] = f.channels.at(channel);
    std::size_t m = 0;
    for (std::size_t k = 0; k < f.rows.size() && m < measured.size(); ++k)
      if (f.rows[k].channel == channel) {
        const double r = f.r[static_cast<Eigen::Index>(k)];
        dr += (modelled[m] - measured[m]) * r, rr += r * r, ++m;
      }
  }
  const double sigma = rr > 0 ? dr / rr : 0.0;
  std::vector<Recording> corrected = prepared.recordings();
  ModelFit g = f;
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double dc = fault_coefficient(g, orthonormal_columns(g.J),
                                        fault_column(g, channel, best.onset_s, best.ramp))
                          .first;
    for (Recording& rec : corrected)
      for (RateGroup& grp : rec.groups)
        if (grp.has(channel)) {
          std::vector<double>& x = grp.channel(channel).samples;
          for (std::size_t k = 0; k < x.size(); ++k) {
            const double dt = grp.time(k) - best.onset_s;
            if (dt >= 0) x[k] += dc * sigma * (best.ramp ? dt : 1.0);
          }
        }
    const PreparedRecordings corrected_series(corrected);
    const IdentificationResult refit = identify_parameters(model, corrected_series, group_options);
    g = evaluate_model_fit(refit.model, corrected_series, group, group_options);
  }
  best.gain = std::max(best.gain, f.cost - g.cost);
  return best;
}

}  // namespace

LeadChannel lead_channel(const Context& x, const Comparison& comparison) {
  LeadChannel out;
  for (const ChannelExcess& c : channel_excess(x.f0)) {
    out.total_excess += c.excess;
    if (!out.lead || c.excess > out.lead->excess) out.lead = c;
  }
  out.alone =
      out.lead && out.total_excess > 0.01 * x.n && out.lead->excess > 0.9 * out.total_excess &&
      out.lead->trend_share > 0.5 &&
      rmse_of(comparison, out.lead->channel) >= 0.5 * sample_noise(x.recordings, out.lead->channel);
  return out;
}

LeadAccount account_for_lead(const Context& x, const LeadChannel& l, const Screened& refit_of,
                             RefitsWithout& without) {
  const CandidateEffect& best = refit_of.c;
  LeadAccount a;
  if (!l.lead) return a;
  const ChannelExcess& lead = *l.lead;
  const auto left_by = [&](const std::vector<ChannelExcess>& excess) -> double {
    for (const ChannelExcess& ce : excess)
      if (ce.channel == lead.channel) return ce.excess;
    return INFINITY;
  };
  const std::vector<std::string>& group = refit_group(best.effect);
  const bool heat_of_the_mechanics =
      &group == &kMechanicalGroup && left_by(refit_of.excess_with) < 0.5 * lead.excess;
  if (l.alone && &group == &kThermalGroup) {
    a.left_with = left_by(refit_of.excess_with);
    a.left_without = left_by(channel_excess(without.fit(kThermalGroup)));
    a.effect_gain = 0.5 * (a.left_without - a.left_with);
    a.fault = sensor_fault_fit(x.model, without.result(kThermalGroup).model, x.prepared,
                               refit_options(x.o, x.model, kThermalGroup, {}), kThermalGroup,
                               lead.channel);
    a.thermal_structure = a.left_with < 0.5 * a.left_without && a.effect_gain > a.fault.gain;
  }
  a.explains = best.explained_fraction * x.f0.cost * 2.0 > 0.5 * lead.excess ||
               heat_of_the_mechanics || a.thermal_structure;
  return a;
}

}  // namespace emadiag::explain_steps

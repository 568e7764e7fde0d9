#include "estimation/kinematic_parity.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "estimation/ema_identification.h"
#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/effective_fraction.h"
#include "lib/numerics/noise_sigma.h"

namespace emadiag {
namespace {

// The prediction-error form of the parity. d_k = x_k - (1 + gamma) n_k - ... is a random walk
// (the integrated speed noise, variance q = (l / 2 pi h sigma_omega)^2 per sample) seen through
// the LVDT's white noise (variance R = sigma_x^2). A Kalman filter for the walk, started diffuse,
// turns any sequence z into its innovations e_k = z_k - m_k, S_k their variance; its gains do not
// depend on z, so e is linear in z and generalized least squares is ordinary least squares on the
// filtered sequences, each innovation weighted by 1 / sqrt(S_k). The innovations are white when
// the model is right, at any recording length.
struct ParityData {
  Eigen::VectorXd x, nut;
  Eigen::VectorXd gain, weight;  // K_k and 1 / sqrt(S_k); weight 0 on the diffuse first sample
  Eigen::MatrixXd Q;             // orthonormal basis of the weighted, filtered nuisance columns
  Eigen::VectorXd x_perp;        // the weighted innovations of x, Q's span projected out
  Eigen::VectorXd nut_f, speed_f, x_f;  // the weighted innovations of n, (l / 2 pi) omega and x
  Eigen::VectorXd relay;                // s_k of the load's relay (empty without a load channel)
  double sigma = 1;

  // weighted innovations of z
  Eigen::VectorXd innovations(const Eigen::VectorXd& z) const {
    Eigen::VectorXd e(z.size());
    double m = 0;
    for (Eigen::Index k = 0; k < z.size(); ++k) {
      const double nu = z(k) - m;
      m += gain(k) * nu;
      e(k) = weight(k) * nu;
    }
    return e;
  }
};

// s_k of the header's relay on the load F: +1 above F_h = 3 sigma_F, -1 below -F_h, else held
// (started at F's sign).
Eigen::VectorXd load_relay(const std::vector<double>& F) {
  const double h = 3.0 * noise_sigma(F);
  Eigen::VectorXd s(static_cast<Eigen::Index>(F.size()));
  double state = F.empty() || F.front() >= 0 ? 1.0 : -1.0;
  for (std::size_t k = 0; k < F.size(); ++k) {
    if (F[k] > h) state = 1.0;
    if (F[k] < -h) state = -1.0;
    s(static_cast<Eigen::Index>(k)) = state;
  }
  return s;
}

ParityData parity_data(const Recording& rec, std::size_t index, double rpr) {
  const RateGroup* g = rec.group_of("velocity");
  if (!g || !g->has("position"))
    throw InputError(fmt::format(
        "recording {}: the kinematic parity needs position and velocity in one rate group",
        index + 1));
  const std::vector<double>& x = g->channel("position").samples;
  const std::vector<double>& w = g->channel("velocity").samples;
  const auto n = static_cast<Eigen::Index>(x.size());
  if (n < 20)
    throw InputError(
        fmt::format("recording {}: {} samples are too few for the kinematic parity (20 at least)",
                    index + 1, n));
  const double h = 1.0 / g->sample_rate_hz();
  ParityData d;
  d.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  d.nut.resize(n);
  d.nut(0) = 0;
  for (Eigen::Index k = 1; k < n; ++k)
    d.nut(k) =
        d.nut(k - 1) +
        rpr * 0.5 * h * (w[static_cast<std::size_t>(k - 1)] + w[static_cast<std::size_t>(k)]);
  d.sigma = noise_sigma(x);
  const double R = d.sigma * d.sigma;
  const double walk = rpr * h * noise_sigma(w);
  const double q = walk * walk;
  d.gain.resize(n), d.weight.resize(n);
  double P = 1e6 * R;  // diffuse: the rod's offset is unknown at the start
  for (Eigen::Index k = 0; k < n; ++k) {
    const double S = P + R;
    d.gain(k) = P / S;
    d.weight(k) = k == 0 ? 0.0 : 1.0 / std::sqrt(S);
    P = P * R / S + q;
  }
  Eigen::VectorXd speed(n);
  for (Eigen::Index k = 0; k < n; ++k) speed(k) = rpr * w[static_cast<std::size_t>(k)];
  if (g->has("load")) d.relay = load_relay(g->channel("load").samples);
  d.nut_f = d.innovations(d.nut);
  d.speed_f = d.innovations(speed);
  d.x_f = d.innovations(d.x);
  Eigen::MatrixXd N(n, 2);
  N.col(0) = d.nut_f;
  N.col(1) = d.speed_f;
  for (Eigen::Index c = 0; c < N.cols(); ++c)
    if (N.col(c).norm() > 0) N.col(c).normalize();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(N);
  d.Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, qr.rank());
  d.x_perp = d.x_f - d.Q * (d.Q.transpose() * d.x_f);
  return d;
}

// o_k of the play `gap` under the flank model
Eigen::VectorXd play(const ParityData& d, double gap, PlayFlank flank) {
  if (flank == PlayFlank::load_force) return 0.5 * gap * d.relay;
  Eigen::VectorXd o = Eigen::VectorXd::Zero(d.nut.size());
  for (Eigen::Index k = 1; k < d.nut.size(); ++k)
    o(k) = std::clamp(o(k - 1) + d.nut(k) - d.nut(k - 1), -0.5 * gap, 0.5 * gap);
  return o;
}

// The weighted innovations of x + o(gap), the nuisance span projected out (dimensionless).
Eigen::VectorXd residual(const ParityData& d, double gap, PlayFlank flank) {
  if (gap <= 0) return d.x_perp;
  const Eigen::VectorXd eo = d.innovations(play(d, gap, flank));
  return d.x_perp + eo - d.Q * (d.Q.transpose() * eo);
}

// Every recording's residual with play `gap`.
std::vector<Eigen::VectorXd> residuals(const std::vector<ParityData>& data, double gap,
                                       PlayFlank flank) {
  std::vector<Eigen::VectorXd> out;
  for (const ParityData& d : data) out.push_back(residual(d, gap, flank));
  return out;
}

double cost_of(const std::vector<Eigen::VectorXd>& r) {
  double c = 0;
  for (const Eigen::VectorXd& x : r) c += 0.5 * x.squaredNorm();
  return c;
}

double cost_of(const std::vector<ParityData>& data, double gap, PlayFlank flank) {
  return cost_of(residuals(data, gap, flank));
}

double lag1_of(const std::vector<Eigen::VectorXd>& r) {
  double num = 0, den = 0;
  for (const Eigen::VectorXd& x : r) {
    const Eigen::Index n = x.size();
    num += x.head(n - 1).dot(x.tail(n - 1));
    den += x.squaredNorm();
  }
  return den > 0 ? num / den : 0.0;
}

// The cost's minimum over [0, max_gap]: a geometric grid from a tenth of the LVDT's noise, then
// golden section between the best grid point's neighbours.
double best_gap(const std::vector<ParityData>& data, double max_gap, PlayFlank flank) {
  const auto cost_of = [&](const std::vector<ParityData>& d, double g) {
    return emadiag::cost_of(d, g, flank);
  };
  double lo_gap = INFINITY;
  for (const ParityData& d : data) lo_gap = std::min(lo_gap, 0.1 * d.sigma);
  std::vector<double> grid{0.0};
  for (double g = std::min(lo_gap, max_gap); g < max_gap; g *= 1.5) grid.push_back(g);
  grid.push_back(max_gap);
  std::vector<double> cost;
  for (double g : grid) cost.push_back(cost_of(data, g));
  const auto j =
      static_cast<std::size_t>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  double a = grid[j == 0 ? 0 : j - 1], b = grid[std::min(j + 1, grid.size() - 1)];
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - phi * (b - a), e = a + phi * (b - a);
  double fc = cost_of(data, c), fe = cost_of(data, e);
  while (b - a > 1e-4 * std::max(b, lo_gap)) {
    if (fc < fe)
      b = e, e = c, fe = fc, c = b - phi * (b - a), fc = cost_of(data, c);
    else
      a = c, c = e, fc = fe, e = a + phi * (b - a), fe = cost_of(data, e);
  }
  const double g = fc < fe ? c : e;
  return std::min(fc, fe) < cost[j] ? g : grid[j];
}

}  // namespace

double KinematicParity::effective_fraction() const {
  return effective_sample_fraction(lag1_with);
}

KinematicLead kinematic_lead(const std::vector<Recording>& recordings, double screw_lead_m) {
  EMADIAG_CHECK(screw_lead_m > 0, "the screw lead must be positive");
  const double rpr = screw_lead_m / (2.0 * M_PI);
  std::vector<Eigen::VectorXd> nut, x;  // each recording's n and x with its speed projected out
  double nn = 0, nx = 0;
  for (std::size_t k = 0; k < recordings.size(); ++k) {
    const ParityData d = parity_data(recordings[k], k, rpr);
    const double ss = d.speed_f.squaredNorm();
    const auto without_speed = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      return ss > 0 ? Eigen::VectorXd(z - d.speed_f * (d.speed_f.dot(z) / ss)) : z;
    };
    nut.push_back(without_speed(d.nut_f));
    x.push_back(without_speed(d.x_f));
    nn += nut.back().squaredNorm(), nx += nut.back().dot(x.back());
  }
  if (!(nn > 0)) return {screw_lead_m, INFINITY};  // the rod never moved
  const double a = nx / nn;
  std::vector<Eigen::VectorXd> r;
  double samples = 0;
  for (std::size_t k = 0; k < nut.size(); ++k) {
    r.push_back(x[k] - a * nut[k]);
    samples += static_cast<double>(r.back().size() - 1);
  }
  // the innovations have unit variance when the noise model is right; their scatter says it
  double scatter = 0;
  for (const Eigen::VectorXd& v : r) scatter += v.squaredNorm();
  scatter /= std::max(1.0, samples - static_cast<double>(r.size()) - 1.0);
  const double f = effective_sample_fraction(lag1_of(r));
  return {a * screw_lead_m, screw_lead_m * std::sqrt(scatter / (f * nn))};
}

bool has_kinematic_parity(const std::vector<Recording>& recordings) {
  return !recordings.empty() && std::all_of(recordings.begin(), recordings.end(), has_rod_position);
}

KinematicParity kinematic_parity(const std::vector<Recording>& recordings, double screw_lead_m,
                                 std::optional<double> gap_m, const KinematicParityOptions& o) {
  EMADIAG_CHECK(screw_lead_m > 0, "the screw lead must be positive");
  const double rpr = screw_lead_m / (2.0 * M_PI);
  std::vector<ParityData> data;
  for (std::size_t k = 0; k < recordings.size(); ++k)
    data.push_back(parity_data(recordings[k], k, rpr));
  const bool load =
      std::all_of(data.begin(), data.end(), [](const ParityData& d) { return d.relay.size() > 0; });
  if (o.flank == PlayFlank::load_force && !load)
    throw InputError(
        "the play's load flank (backlash_flank = 1) needs a load channel in the position's rate "
        "group of every recording");
  KinematicParity p;
  p.flank = o.flank.value_or(PlayFlank::motion);
  p.gap_m = gap_m ? std::max(0.0, *gap_m) : best_gap(data, o.max_gap_m, p.flank);
  if (!gap_m && !o.flank && load) {  // both flank models: the better one
    const double by_load = best_gap(data, o.max_gap_m, PlayFlank::load_force);
    if (cost_of(data, by_load, PlayFlank::load_force) < cost_of(data, p.gap_m, p.flank))
      p.gap_m = by_load, p.flank = PlayFlank::load_force;
  }
  const std::vector<Eigen::VectorXd> without = residuals(data, 0.0, p.flank),
                                     with = residuals(data, p.gap_m, p.flank);
  p.cost_without = cost_of(without);
  p.cost_with = cost_of(with);
  p.lag1_without = lag1_of(without);
  p.lag1_with = lag1_of(with);
  p.sigma_m = data.front().sigma;
  for (std::size_t j = 0; j < data.size(); ++j) {
    const ParityData& d = data[j];
    p.samples += static_cast<std::size_t>(d.x.size());
    // the rod one step ahead through the filter: x minus the innovation (unweighted)
    const Eigen::VectorXd& r = with[j];
    std::vector<double> y(d.x.data(), d.x.data() + d.x.size()), yhat(y);
    for (std::size_t k = 1; k < y.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      yhat[k] -= r(i) / d.weight(i);
    }
    p.position.emplace_back(std::move(y), std::move(yhat));
  }
  if (!gap_m && p.gap_m > 0) {
    // the profile cost's curvature: its second difference over +-5 % of the gap
    const double step = 0.05 * p.gap_m;
    const double curvature = (cost_of(data, p.gap_m + step, p.flank) - 2.0 * p.cost_with +
                              cost_of(data, p.gap_m - step, p.flank)) /
                             (step * step);
    if (curvature > 0) p.gap_stderr_m = 1.0 / std::sqrt(p.effective_fraction() * curvature);
  }
  return p;
}

double flank_value(PlayFlank f) {
  return f == PlayFlank::load_force ? 1.0 : 0.0;
}

PlayFlank flank_of_value(double v) {
  return v >= 0.5 ? PlayFlank::load_force : PlayFlank::motion;
}

KinematicParity kinematic_parity_of(const EmaModel& model, const std::vector<Recording>& recordings,
                                    bool fit_gap, bool fit_flank) {
  const double lead = model.parameter("screw_lead_m");
  const Parameter* play = model.kinematic_play();
  const Parameter* flank = model.parameter_with_role(ParameterRole::kinematic_flank);
  KinematicParityOptions o;
  o.flank = flank ? flank_of_value(flank->value) : PlayFlank::motion;
  if (!fit_gap) return kinematic_parity(recordings, lead, play ? play->value : 0.0, o);
  // the model's own bound when it has the play, else the catalog's
  o.max_gap_m = play ? play->max : catalog_parameter_with_role(ParameterRole::kinematic_play)->max;
  if (fit_flank) o.flank = std::nullopt;
  return kinematic_parity(recordings, lead, std::nullopt, o);
}

}  // namespace emadiag

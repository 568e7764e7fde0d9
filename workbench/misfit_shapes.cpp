#include "workbench/misfit_shapes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/numerics/chi_square.h"
#include "lib/numerics/orthonormal_columns.h"

namespace emadiag {
namespace {

struct Shape {
  std::string key, words;
  std::function<double(const ResidualRow&)> g;
  bool friction_like = false;
};

// The catalog effect whose torque has the shape `key` (EffectTraits::misfit_shape), or "".
std::string catalog_effect_of_shape(std::string_view key) {
  for (const Effect* e : effects_catalog())
    if (e->traits().misfit_shape == key) return std::string(e->name());
  return "";
}

double sign_of(double v) {
  return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0;
}

std::vector<Shape> dictionary(const ModelFit& fit, const MisfitShapeOptions& o) {
  const double band = o.speed_band_rad_s;
  std::vector<Shape> d{
      {"dry_friction", "dry friction opposing the motion, of constant magnitude",
       [](const ResidualRow& r) { return std::tanh(r.speed / 0.5); }, true},
      {"low_speed_friction",
       fmt::format("friction at low speed, falling off over {:g} rad/s", band),
       [band](const ResidualRow& r) {
         return sign_of(r.speed) * std::exp(-std::abs(r.speed) / band);
       },
       true},
      {"speed_squared",
       "a torque opposing the motion that grows as the square of the speed (omega |omega|: "
       "churning, seals, a fan)",
       [](const ResidualRow& r) { return r.speed * std::abs(r.speed); }, true},
      {"abs_acceleration",
       "a torque in proportion to |acceleration|, in both directions of the acceleration",
       [](const ResidualRow& r) { return std::abs(r.acceleration); }},
      {"back_driven_load",
       "a torque in proportion to the load while the load back-drives the motor",
       [](const ResidualRow& r) { return r.load * r.speed < 0 ? r.load : 0.0; }},
      {"rod_position",
       "a torque in proportion to the rod's position (a spring the load cell does not see)",
       [](const ResidualRow& r) { return r.position; }},
  };
  // five equal bands of the stroke, dry friction on each
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const ResidualRow& r : fit.rows)
    if (r.channel == "velocity") lo = std::min(lo, r.position), hi = std::max(hi, r.position);
  if (hi > lo) {
    const double w = (hi - lo) / 5;
    for (int b = 0; b < 5; ++b) {
      const double a = lo + b * w, z = a + w;
      d.push_back({fmt::format("stroke_band_{}", b + 1),
                   fmt::format("dry friction on a band of the stroke, rod at {:.1f} to {:.1f} mm",
                               1e3 * a, 1e3 * z),
                   [a, z](const ResidualRow& r) {
                     return r.position >= a && r.position < z ? std::tanh(r.speed / 0.5) : 0.0;
                   },
                   true});
    }
  }
  return d;
}

}  // namespace

std::vector<MisfitShape> screen_misfit_shapes(const ModelFit& fit, double effective_fraction,
                                              double inertia_kg_m2, double step_s,
                                              const MisfitShapeOptions& options) {
  EMADIAG_CHECK(fit.J.rows() == fit.r.size(), "the fit's Jacobian of the model's own columns");
  EMADIAG_CHECK(effective_fraction > 0 && inertia_kg_m2 > 0 && step_s > 0,
                "positive fraction, inertia and step");
  const auto sigma = fit.sigma.find("velocity");
  if (sigma == fit.sigma.end()) return {};
  const Eigen::MatrixXd Qb = orthonormal_columns(fit.J);
  const Eigen::VectorXd r_perp = fit.r - Qb * (Qb.transpose() * fit.r);
  const double to_torque = inertia_kg_m2 * sigma->second / step_s;
  std::vector<MisfitShape> out;
  for (const Shape& s : dictionary(fit, options)) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(fit.r.size());
    for (std::size_t k = 0; k < fit.rows.size(); ++k)
      if (fit.rows[k].channel == "velocity") g[static_cast<Eigen::Index>(k)] = s.g(fit.rows[k]);
    const Eigen::VectorXd g_perp = g - Qb * (Qb.transpose() * g);
    const double n2 = g_perp.squaredNorm();
    // a shape the model's own parameters hold entirely (|g_perp| < 1e-6 |g|) says nothing
    if (!(n2 > 1e-12 * g.squaredNorm()) || n2 == 0) continue;
    const double proj = g_perp.dot(r_perp);
    MisfitShape m;
    m.shape = s.key;
    m.words = s.words;
    m.catalog_effect = catalog_effect_of_shape(s.key);
    m.friction_like = s.friction_like;
    m.score = effective_fraction * proj * proj / n2;
    m.p_value = 1.0 - chi_square_cdf(m.score, 1.0);
    m.amplitude_Nm = to_torque * proj / n2;
    out.push_back(std::move(m));
  }
  std::sort(out.begin(), out.end(),
            [](const MisfitShape& a, const MisfitShape& b) { return a.score > b.score; });
  return out;
}

}  // namespace emadiag

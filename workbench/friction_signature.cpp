#include "workbench/friction_signature.h"

#include <algorithm>
#include <cmath>

#include "lib/error.h"

namespace emadiag {
namespace {

struct Moments {
  std::size_t n = 0;
  double sum = 0, sum2 = 0;
  void add(double v) { ++n, sum += v, sum2 += v * v; }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
  double z(double f) const {
    if (n < 2) return 0.0;
    const double m = mean(), var = std::max(0.0, sum2 / static_cast<double>(n) - m * m);
    const double se = std::sqrt(var / std::max(1.0, f * static_cast<double>(n)));
    return se > 0 ? m / se : 0.0;
  }
};

}  // namespace

bool FrictionSignature::holds(double z_accept, double z_reject, double min_share) const {
  return z_all > z_accept && most_contrary(min_share).z > -z_reject;
}

const FrictionQuadrant& FrictionSignature::most_contrary(double min_share) const {
  std::size_t all = 0;
  for (const FrictionQuadrant& q : quadrants) all += q.rows;
  const FrictionQuadrant* worst = nullptr;
  for (const FrictionQuadrant& q : quadrants)
    if (static_cast<double>(q.rows) >= min_share * static_cast<double>(all) &&
        (!worst || q.z < worst->z))
      worst = &q;
  return worst ? *worst : quadrants.front();
}

FrictionSignature low_speed_friction_signature(const ModelFit& fit, double band_rad_s,
                                               double effective_fraction) {
  EMADIAG_CHECK(band_rad_s > 0 && effective_fraction > 0, "a positive band and fraction");
  std::array<Moments, 4> q;
  Moments all;
  for (std::size_t k = 0; k < fit.rows.size(); ++k) {
    const ResidualRow& row = fit.rows[k];
    if (row.channel != "velocity" || row.speed == 0 || std::abs(row.speed) >= band_rad_s) continue;
    const double s = row.speed > 0 ? 1.0 : -1.0;
    const double e = fit.r[static_cast<Eigen::Index>(k)] * s;
    const bool driving = row.load * row.speed > 0;
    q[(s > 0 ? 0 : 2) + (driving ? 0 : 1)].add(e);
    all.add(e);
  }
  FrictionSignature out;
  out.band_rad_s = band_rad_s;
  for (int i = 0; i < 4; ++i) {
    FrictionQuadrant& fq = out.quadrants[static_cast<std::size_t>(i)];
    fq.speed_sign = i < 2 ? 1 : -1;
    fq.power_sign = i % 2 == 0 ? 1 : -1;
    fq.rows = q[static_cast<std::size_t>(i)].n;
    fq.mean_excess = q[static_cast<std::size_t>(i)].mean();
    fq.z = q[static_cast<std::size_t>(i)].z(effective_fraction);
  }
  out.z_all = all.z(effective_fraction);
  return out;
}

}  // namespace emadiag

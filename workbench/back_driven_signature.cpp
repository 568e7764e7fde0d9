#include "workbench/back_driven_signature.h"

#include <cmath>

#include "lib/error.h"

namespace emadiag {

BackDrivenSignature back_driven_signature(const ModelFit& fit, double rod_per_radian,
                                          double far_power_W, double effective_fraction) {
  EMADIAG_CHECK(rod_per_radian > 0 && far_power_W > 0 && effective_fraction > 0,
                "positive lead, power and fraction");
  double n = 0, sum = 0, sum2 = 0;
  for (std::size_t k = 0; k < fit.rows.size(); ++k) {
    const ResidualRow& row = fit.rows[k];
    if (row.channel != "velocity") continue;
    const double power = rod_per_radian * row.load * row.speed;
    if (power > -far_power_W) continue;
    const double e = fit.r[static_cast<Eigen::Index>(k)] * (row.load > 0 ? 1.0 : -1.0);
    n += 1, sum += e, sum2 += e * e;
  }
  BackDrivenSignature out;
  out.far_power_W = far_power_W;
  out.rows = static_cast<std::size_t>(n);
  if (n >= 2) {
    const double m = sum / n, var = std::max(0.0, sum2 / n - m * m);
    const double se = std::sqrt(var / std::max(1.0, effective_fraction * n));
    out.z = se > 0 ? m / se : 0.0;
  }
  return out;
}

}  // namespace emadiag

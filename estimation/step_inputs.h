#pragma once
// The measured inputs (current, load) one RK4 step of the one-step rows reads: at the step's
// start, middle and end. Internal to the estimation layer.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "estimation/identification_series.h"
#include "lib/numerics/lane_dual.h"

namespace emadiag::detail {

// The inputs of one RK4 step from sample k: at its start, its middle and its end. Mid-step inputs
// by cubic (Catmull-Rom) interpolation: the current moves within a sample (1 kHz loop) and a
// straight line between samples would bias the inertia.
template <class In>
struct StepInputs {
  In i0, im, i1, f0, fm, f1;
};

inline StepInputs<double> step_inputs(const Series& s, std::size_t k) {
  const std::size_t km = k > 0 ? k - 1 : k, kp = std::min(k + 2, s.i.size() - 1);
  const auto mid = [&](const std::vector<double>& y) {
    return (-y[km] + 9.0 * y[k] + 9.0 * y[k + 1] - y[kp]) / 16.0;
  };
  return {s.i[k], mid(s.i), s.i[k + 1], s.f[k], mid(s.f), s.f[k + 1]};
}

// y[k], y[k + 2], y[k + 4], y[k + 6]: a sample of four consecutive one-step segments side by
// side, loaded as one vector. (Lanes written one by one and read back whole stall the CPU's store
// forwarding: the plain pass took 10 % longer so.)
inline Lanes every_other(const std::vector<double>& y, std::size_t k) {
  return Eigen::Map<const Lanes, Eigen::Unaligned, Eigen::InnerStride<2>>(y.data() + k);
}

// The inputs of four one-step segments side by side, from samples k, k + 2, k + 4, k + 6: as
// step_inputs(s, k) lane by lane, where the interpolation reaches past the record's ends.
inline StepInputs<Lanes> step_inputs_every_other(const Series& s, std::size_t k) {
  if (k == 0 || k + 8 >= s.i.size()) {
    StepInputs<Lanes> u;
    for (int l = 0; l < 4; ++l) {
      const StepInputs<double> a = step_inputs(s, k + 2 * static_cast<std::size_t>(l));
      u.i0[l] = a.i0, u.im[l] = a.im, u.i1[l] = a.i1, u.f0[l] = a.f0, u.fm[l] = a.fm,
      u.f1[l] = a.f1;
    }
    return u;
  }
  const auto mid = [&](const std::vector<double>& y) -> Lanes {
    return (-every_other(y, k - 1) + 9.0 * every_other(y, k) + 9.0 * every_other(y, k + 1) -
            every_other(y, k + 2)) /
           16.0;
  };
  return {every_other(s.i, k), mid(s.i), every_other(s.i, k + 1),
          every_other(s.f, k), mid(s.f), every_other(s.f, k + 1)};
}

}  // namespace emadiag::detail

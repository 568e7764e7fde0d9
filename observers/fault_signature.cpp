#include "observers/fault_signature.h"

#include <algorithm>

namespace emadiag {

const std::vector<FaultSignature>& ema_fault_signatures() {
  static const std::vector<FaultSignature> kSignatures{
      {"position", {"kinematic", "tracking"}, {}},
      {"velocity", {"kinematic"}, {"torque_bias", "torque_gain", "thermal_nut"}},
      {"current", {"current", "torque_bias"}, {"torque_gain", "thermal_motor"}},
      {"load", {"torque_bias"}, {"torque_gain", "thermal_nut"}},
      {"temp_motor", {"thermal_motor"}, {}},
      {"temp_nut", {"thermal_nut"}, {}},
      {"accel_x", {"accel_x"}, {"accel_common"}},
      {"accel_y", {"accel_y"}, {"accel_common"}},
      {"accel_z", {"accel_z"}, {"accel_common"}},
      {"accel_nut", {"accel_nut"}, {"accel_common"}},
      {"phase_currents", {"current"}, {}},
      // The screw, by two patterns. A jam: the efficiency falls (torque gain), the nut heats and
      // everything vibrates more. A spall: vibration impulses on every axis, little drag or heat.
      {"screw",
       {"torque_gain", "thermal_nut", "accel_common"},
       {"torque_bias", "thermal_motor", "accel_x", "accel_y", "accel_z", "accel_nut", "current"}},
      {"screw",
       {"accel_common"},
       {"torque_bias", "torque_gain", "thermal_nut", "accel_x", "accel_y", "accel_z", "accel_nut"}},
  };
  return kSignatures;
}

IsolationDecision isolate(const std::set<std::string>& alarmed,
                          const std::vector<FaultSignature>& signatures,
                          const std::string& dominant) {
  IsolationDecision d;
  if (alarmed.empty()) return d;
  struct Scored {
    const FaultSignature* s;
    double coverage;
    bool dominant;  // the largest residual is one this candidate must move
  };
  std::vector<Scored> ok;
  for (const FaultSignature& s : signatures) {
    const bool consistent = std::all_of(alarmed.begin(), alarmed.end(), [&](const std::string& r) {
      return s.strong.count(r) || s.weak.count(r);
    });
    if (!consistent) continue;
    const auto hits = std::count_if(s.strong.begin(), s.strong.end(),
                                    [&](const std::string& r) { return alarmed.count(r) > 0; });
    if (hits == 0) continue;
    ok.push_back({&s, static_cast<double>(hits) / static_cast<double>(s.strong.size()),
                  s.strong.count(dominant) > 0});
  }
  std::stable_sort(ok.begin(), ok.end(), [](const Scored& a, const Scored& b) {
    if (a.coverage != b.coverage) return a.coverage > b.coverage;
    if (a.dominant != b.dominant) return a.dominant;
    return a.s->strong.size() < b.s->strong.size();
  });
  for (const Scored& s : ok)
    if (std::find(d.consistent.begin(), d.consistent.end(), s.s->points_to) == d.consistent.end())
      d.consistent.push_back(s.s->points_to);
  if (ok.empty()) {
    d.points_to = "unknown";
    return d;
  }
  d.points_to = ok.front().s->points_to;
  d.coverage = ok.front().coverage;
  return d;
}

}  // namespace emadiag

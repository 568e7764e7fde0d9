#include "datasets/sensor_fault_sink.h"

#include <fmt/format.h>

#include "lib/error.h"

namespace emadiag {

SensorFaultSink::SensorFaultSink(RecordingSink& downstream, std::vector<SensorFaultSpec> faults,
                                 std::uint64_t seed, double run_end_s, std::string stream_label)
    : downstream_(downstream),
      specs_(std::move(faults)),
      seed_(seed),
      run_end_s_(run_end_s),
      label_(std::move(stream_label)) {}

void SensorFaultSink::begin(const Metadata& metadata, const std::vector<RateGroupLayout>& groups) {
  injectors_.clear();
  for (const SensorFaultSpec& s : specs_) {
    bool found = false;
    for (std::size_t g = 0; g < groups.size() && !found; ++g)
      for (std::size_t k = 0; k < groups[g].names.size() && !found; ++k)
        if (groups[g].names[k] == s.channel) {
          injectors_.push_back(
              {g, k,
               SensorFaultInjector(s, groups[g].sample_rate_hz, run_end_s_,
                                   Rng::derive(seed_, "fault:" + s.channel + label_))});
          found = true;
        }
    if (!found) throw InputError(fmt::format("sensor fault on unknown channel '{}'", s.channel));
  }
  written_.assign(groups.size(), 0);
  scratch_.assign(injectors_.size(), {});
  downstream_.begin(metadata, groups);
}

void SensorFaultSink::write(std::size_t g, const std::vector<std::span<const double>>& columns) {
  std::vector<std::span<const double>> out = columns;
  for (std::size_t k = 0; k < injectors_.size(); ++k) {
    Injector& inj = injectors_[k];
    if (inj.group != g) continue;
    const std::span<const double> in = out[inj.column];  // a column may carry several faults
    scratch_[k].assign(in.begin(), in.end());
    inj.fault.apply(scratch_[k], written_[g]);
    out[inj.column] = scratch_[k];
  }
  written_[g] += columns.empty() ? 0 : columns.front().size();
  downstream_.write(g, out);
}

}  // namespace emadiag

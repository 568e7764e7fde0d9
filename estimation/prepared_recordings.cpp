#include "estimation/prepared_recordings.h"

#include "estimation/identification_series.h"

namespace emadiag {

using detail::LoadChannel;
using detail::Series;

PreparedRecordings::PreparedRecordings(const std::vector<Recording>& recordings)
    : recordings_(&recordings),
      series_(std::make_unique<std::vector<Series>>(
          detail::series_of(recordings, LoadChannel::kOptional))) {
  const std::vector<std::vector<std::size_t>> steps = detail::unresolved_steps(*series_);
  unresolved_input_times_.resize(series_->size());
  for (std::size_t r = 0; r < series_->size(); ++r)
    for (std::size_t k : steps[r])
      unresolved_input_times_[r].push_back(static_cast<double>(k) * (*series_)[r].h);
  detail::warn_unresolved_inputs(*series_, input_resolution_warnings_);
}

PreparedRecordings::~PreparedRecordings() = default;
PreparedRecordings::PreparedRecordings(PreparedRecordings&&) noexcept = default;
PreparedRecordings& PreparedRecordings::operator=(PreparedRecordings&&) noexcept = default;

double PreparedRecordings::speed_sample_period_s(std::size_t r) const {
  return series_->at(r).h;
}

const std::vector<Series>& PreparedRecordings::series_for(const EmaModel& model) const {
  if (detail::load_channel_for(model) == LoadChannel::kRequired)
    for (std::size_t k = 0; k < recordings_->size(); ++k)
      detail::require_load((*recordings_)[k], k);
  return *series_;
}

}  // namespace emadiag

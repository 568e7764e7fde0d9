#pragma once
// The recordings as identification reads them, prepared once: a workspace in the sense of
// Pinocchio's Model/Data. Per recording it holds the speed rate group's channels as series at
// one sample period (velocity, position, current, load, temperatures), the inputs' noise levels
// (noise_sigma), and the times of the input steps the samples do not resolve.
//
// explain evaluates and refits one model dozens of times on the same recordings; given a
// PreparedRecordings, identify_parameters and evaluate_model_fit read these instead of turning
// the recordings into series again at every call. It refers to the recordings it was made from
// (no copy): they must outlive it, unchanged.
#include <memory>
#include <string>
#include <vector>

#include "lib/model/ema_model.h"
#include "lib/recording.h"

namespace emadiag {

namespace detail {
struct Series;
}

class PreparedRecordings {
 public:
  /// InputError when there is no recording, or one lacks the velocity or the current in one rate
  /// group (naming the recording and the channel).
  explicit PreparedRecordings(const std::vector<Recording>& recordings);
  PreparedRecordings(std::vector<Recording>&&) = delete;  // it would outlive a temporary
  ~PreparedRecordings();
  PreparedRecordings(PreparedRecordings&&) noexcept;
  PreparedRecordings& operator=(PreparedRecordings&&) noexcept;

  const std::vector<Recording>& recordings() const { return *recordings_; }

  /// Per recording, the times [s] of the samples after which the current or the load jumps
  /// within one sample (what a one-step prediction cannot resolve).
  const std::vector<std::vector<double>>& unresolved_input_times() const {
    return unresolved_input_times_;
  }
  /// One warning per recording with more such steps than a smooth recording has.
  const std::vector<std::string>& input_resolution_warnings() const {
    return input_resolution_warnings_;
  }

  /// Recording `r`'s speed sample period [s]: the one-step rows' step.
  double speed_sample_period_s(std::size_t r) const;

  /// The series `model` is fitted on (the estimation layer's view; a recording without a load
  /// channel reads a load of 0). InputError naming the first recording without a load when the
  /// model does not estimate it.
  const std::vector<detail::Series>& series_for(const EmaModel& model) const;

 private:
  const std::vector<Recording>* recordings_;
  std::unique_ptr<std::vector<detail::Series>> series_;
  std::vector<std::vector<double>> unresolved_input_times_;
  std::vector<std::string> input_resolution_warnings_;
};

}  // namespace emadiag

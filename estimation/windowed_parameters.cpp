#include "estimation/windowed_parameters.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>

#include "lib/error.h"

namespace emadiag {

WindowedParameterEstimator::WindowedParameterEstimator(const EmaModel& model,
                                                       WindowedParameterOptions options)
    : options_(options),
      Kt_(model.parameter("torque_constant_Nm_A")),
      J_(model.parameter("inertia_kg_m2")),
      lead_(model.parameter("screw_lead_m")) {
  const double eta = model.parameter("efficiency");
  prior_ = {1.0 / eta, eta, model.parameter("viscous_friction_Nm_s_rad"), 0.0};
}

void WindowedParameterEstimator::begin(const Metadata&,
                                       const std::vector<RateGroupLayout>& groups) {
  windows_.clear();
  have_previous_ = false;
  hop_ = previous_ = Sums{};
  in_hop_ = seen_ = 0;
  bool found = false;
  for (std::size_t g = 0; g < groups.size() && !found; ++g) {
    const auto& n = groups[g].names;
    const auto at = [&](const char* name) {
      return static_cast<std::size_t>(std::find(n.begin(), n.end(), name) - n.begin());
    };
    if (at("current") < n.size() && at("velocity") < n.size() && at("load") < n.size()) {
      group_ = g, col_i_ = at("current"), col_w_ = at("velocity"), col_F_ = at("load");
      rate_ = groups[g].sample_rate_hz;
      found = true;
    }
  }
  if (!found)
    throw InputError(
        "the windowed efficiency and friction need 'current', 'velocity' and 'load' "
        "in one rate group");
  hop_samples_ = static_cast<std::size_t>(std::llround(options_.hop_s * rate_));
}

void WindowedParameterEstimator::add_sample(double i, double omega_dot, double omega, double F) {
  const double tau_s = lead_ / (2.0 * M_PI) * F;
  const bool motoring = tau_s * omega >= 0;
  const std::array<double, 4> phi = {motoring ? tau_s : 0.0, motoring ? 0.0 : tau_s, omega,
                                     std::tanh(omega / options_.coulomb_smoothing)};
  const double y = Kt_ * i - J_ * omega_dot;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) hop_.A[static_cast<std::size_t>(4 * r + c)] += phi[r] * phi[c];
    hop_.b[static_cast<std::size_t>(r)] += phi[r] * y;
  }
}

void WindowedParameterEstimator::write(std::size_t g,
                                       const std::vector<std::span<const double>>& c) {
  if (g != group_) return;
  const std::size_t rows = c.empty() ? 0 : c.front().size();
  for (std::size_t k = 0; k < rows; ++k) {
    // shift in the newest sample; the middle one (k - 1) gets its central-difference omega'
    for (auto* v : {&last_i_, &last_w_, &last_F_}) (*v)[0] = (*v)[1], (*v)[1] = (*v)[2];
    last_i_[2] = c[col_i_][k], last_w_[2] = c[col_w_][k], last_F_[2] = c[col_F_][k];
    ++seen_;
    if (seen_ >= 3)
      add_sample(last_i_[1], 0.5 * rate_ * (last_w_[2] - last_w_[0]), last_w_[1], last_F_[1]);
    // the hop closes when its last sample has been added (one sample later than it arrived)
    if (seen_ >= 2 && ++in_hop_ == hop_samples_) close_hop();
  }
}

void WindowedParameterEstimator::end() {
  if (seen_ < 2) return;
  add_sample(last_i_[2], rate_ * (last_w_[2] - last_w_[1]), last_w_[2], last_F_[2]);
  if (++in_hop_ == hop_samples_) close_hop();
}

void WindowedParameterEstimator::close_hop() {
  in_hop_ = 0;
  if (have_previous_) {
    Eigen::Matrix4d A;
    Eigen::Vector4d b;
    for (int r = 0; r < 4; ++r) {
      b[r] = hop_.b[static_cast<std::size_t>(r)] + previous_.b[static_cast<std::size_t>(r)];
      for (int cc = 0; cc < 4; ++cc)
        A(r, cc) = hop_.A[static_cast<std::size_t>(4 * r + cc)] +
                   previous_.A[static_cast<std::size_t>(4 * r + cc)];
    }
    const double scale = A.diagonal().maxCoeff();
    for (int r = 0; r < 4; ++r) {
      const double w = options_.ridge * std::max(A(r, r), 1e-12 * scale) + 1e-300;
      A(r, r) += w;
      b[r] += w * prior_[static_cast<std::size_t>(r)];
    }
    const Eigen::Vector4d theta = A.ldlt().solve(b);
    WindowedParameters p;
    p.end_s = options_.hop_s * static_cast<double>(windows_.size() + 2);
    p.efficiency_drive = theta[0] != 0 ? 1.0 / theta[0] : 0.0;
    p.efficiency_back = theta[1];
    p.viscous_friction = theta[2];
    p.coulomb_friction = theta[3];
    windows_.push_back(p);
  }
  previous_ = hop_;
  hop_ = Sums{};
  have_previous_ = true;
}

}  // namespace emadiag

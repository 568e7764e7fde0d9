#include "estimation/ema_output_error.h"

#include <algorithm>
#include <cmath>

#include "estimation/pass_scalars.h"
#include "lib/numerics/tall_gram.h"

namespace emadiag::detail {

Eigen::MatrixXd EmaOutputError::normal_matrix(const Eigen::MatrixXd& J) const {
  const std::vector<int> all = all_columns(static_cast<int>(J.cols()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(J.cols(), J.cols());
  for (std::size_t s = 0; s < data_.size(); ++s) {
    const Eigen::Index r0 = mechanical_row_[s], t0 = thermal_row_[s];
    const Eigen::Index t1 = s + 1 < data_.size() ? mechanical_row_[s + 1] : J.rows();
    add_tall_gram(J.middleRows(r0, t0 - r0), mechanical_columns_, H);
    add_tall_gram(J.middleRows(t0, t1 - t0), all, H);
  }
  return H;
}

std::vector<int> EmaOutputError::outlying_rows(const Eigen::VectorXd& r, double k,
                                               double max_fraction, bool& capped) const {
  std::vector<int> out;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    if (segment_length(s) != 2) continue;
    const int rows_per_step = s.has_x ? 2 : 1;
    const int r0 = mechanical_row_[s_index], r1 = thermal_row_[s_index];
    for (int channel = 0; channel < rows_per_step; ++channel) {
      std::vector<double> a;
      for (int row = r0 + channel; row < r1; row += rows_per_step) a.push_back(std::abs(r[row]));
      if (a.empty()) continue;
      std::vector<double> sorted = a;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      double level = k * 1.4826 * sorted[sorted.size() / 2];
      const auto allowed = static_cast<std::size_t>(max_fraction * static_cast<double>(a.size()));
      const auto beyond = static_cast<std::size_t>(
          std::count_if(a.begin(), a.end(), [&](double v) { return v > level; }));
      if (beyond > allowed) {
        capped = true;
        std::nth_element(sorted.begin(), sorted.end() - static_cast<std::ptrdiff_t>(allowed) - 1,
                         sorted.end());
        level = sorted[sorted.size() - allowed - 1];
      }
      for (std::size_t j = 0; j < a.size(); ++j)
        if (a[j] > level) out.push_back(r0 + channel + static_cast<int>(j) * rows_per_step);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool EmaOutputError::evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& r,
                              Eigen::MatrixXd* J) const {
  // The two per-segment nuisance directions exist only where segments are projected (longer than
  // one step); without them and without a Jacobian nothing needs a derivative, and the pass in
  // double is several times cheaper than the same arithmetic carried in Duals.
  const bool projected = std::any_of(data_.begin(), data_.end(),
                                     [&](const Series& d) { return segment_length(d) > 2; });
  r.resize(residual_count_);
  if (J) zero_unwritten_jacobian(*J);
  const int mechanical_width =
      (J ? static_cast<int>(mechanical_columns_.size()) : 0) + (projected ? 2 : 0);
  const bool ok = with_directions(mechanical_width, [&](auto scalar) {
    return mechanical_pass<decltype(scalar)>(q, r, J, projected);
  });
  if (!ok) return false;
  if (thermal_count() > 0)
    with_directions(J ? parameter_count() : 0,
                    [&](auto scalar) { thermal_pass<decltype(scalar)>(q, r, J); });
  return r.allFinite();  // a non-finite Jacobian is the caller's to check (it is 17 MB here)
}

std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>
EmaOutputError::predictions(const Eigen::VectorXd& r) const {
  // Measured and modelled values, concatenated over recordings: undo the weights of the residuals
  // (projected mechanics: the re-anchored segment predictions).
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> out;
  int row = 0;
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    const std::size_t L = segment_length(s);
    for (std::size_t k0 = 0; k0 + L <= s.w.size(); k0 += segment_stride(s))
      for (std::size_t j = 1; j < L; ++j) {
        out["velocity"].first.push_back(s.w[k0 + j]);
        out["velocity"].second.push_back(s.w[k0 + j] + r[row++] * sigma_w_[s_index]);
        if (s.has_x) {
          out["position"].first.push_back(s.x[k0 + j]);
          out["position"].second.push_back(s.x[k0 + j] + r[row++] * sigma_x_[s_index]);
        }
      }
    if (!s.has_thermal) continue;
    const std::size_t B = block_length(s), blocks = s.w.size() / B;
    for (std::size_t b = 0; b < blocks; ++b) {
      const double mw = blocks_[s_index].tw[b], mn = blocks_[s_index].tn[b];
      const double scale = std::sqrt(static_cast<double>(B));
      out["temp_motor"].first.push_back(mw);
      out["temp_motor"].second.push_back(mw + r[row++] * sigma_tw_[s_index] / scale);
      out["temp_nut"].first.push_back(mn);
      out["temp_nut"].second.push_back(mn + r[row++] * sigma_tn_[s_index] / scale);
    }
  }
  return out;
}

std::vector<ResidualRow> EmaOutputError::row_info() const {
  std::vector<ResidualRow> out;
  out.reserve(static_cast<std::size_t>(residual_count_));
  for (std::size_t s_index = 0; s_index < data_.size(); ++s_index) {
    const Series& s = data_[s_index];
    const std::size_t L = segment_length(s), n = s.w.size();
    const auto at = [&](const char* channel, std::size_t k) {
      const std::size_t a = k > 0 ? k - 1 : k, b = std::min(n - 1, k + 1);
      return ResidualRow{
          channel,
          s_index,
          static_cast<double>(k) * s.h,
          s.w[k],
          (s.w[b] - s.w[a]) / (static_cast<double>(b - a) * s.h),
          model_.load_force(s.has_x ? s.x[k] / model_.rod_per_radian() : 0.0, s.w[k], s.f[k]),
          s.i[k],
          s.has_thermal ? s.tn[k] : NAN,
          s.has_x ? s.x[k] : NAN};
    };
    for (std::size_t k0 = 0; k0 + L <= n; k0 += segment_stride(s))
      for (std::size_t j = 1; j < L; ++j) {
        out.push_back(at("velocity", k0 + j));
        if (s.has_x) out.push_back(at("position", k0 + j));
      }
    if (!s.has_thermal) continue;
    const std::size_t B = block_length(s), blocks = n / B;
    for (std::size_t b = 0; b < blocks; ++b) {
      out.push_back(at("temp_motor", b * B + B / 2));
      out.push_back(at("temp_nut", b * B + B / 2));
    }
  }
  return out;
}

}  // namespace emadiag::detail

#include "classifier/diagnosis_metrics.h"

#include <algorithm>
#include <cmath>

#include "lib/error.h"
#include "lib/numerics/student_t.h"

namespace emadiag {
namespace {
bool component(int k) {
  return k == 1 || k == 2;
}
bool sensor(int k) {
  return k >= 3 && k <= 6;
}
double ratio(double a, double b) {
  return b > 0 ? a / b : 0.0;
}
}  // namespace

int diagnosis_class_index(const std::string& name) {
  for (int k = 0; k < kDiagnosisClasses; ++k)
    if (name == kDiagnosisClassNames[static_cast<std::size_t>(k)]) return k;
  return name == "nominal" ? 0 : -1;
}

void ConfusionMatrix::add(int truth, int decided, double weight) {
  EMADIAG_CHECK(truth >= 0 && truth < kDiagnosisClasses, "true class in range");
  EMADIAG_CHECK(decided >= -1 && decided < kDiagnosisClasses, "decided class in range");
  count[static_cast<std::size_t>(truth)]
       [static_cast<std::size_t>(decided < 0 ? kDiagnosisClasses : decided)] += weight;
}

ConfusionMatrix& ConfusionMatrix::operator+=(const ConfusionMatrix& o) {
  for (std::size_t i = 0; i < count.size(); ++i)
    for (std::size_t j = 0; j < count[i].size(); ++j) count[i][j] += o.count[i][j];
  return *this;
}

double ConfusionMatrix::row_total(int truth) const {
  double s = 0;
  for (double v : count[static_cast<std::size_t>(truth)]) s += v;
  return s;
}

DiagnosisMetrics diagnosis_metrics(const ConfusionMatrix& c) {
  const auto C = [&](int i, int j) {
    return c.count[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  };
  double fp = 0, fn = 0, mc = 0, ni = 0, iso_c = 0, iso_s = 0, diag = 0;
  double faults = 0, all = 0, n_comp = 0, n_sens = 0;
  for (int i = 0; i < kDiagnosisClasses; ++i) {
    const double n = c.row_total(i);
    all += n;
    ni += C(i, kDiagnosisClasses);
    diag += C(i, i);
    if (i > 0) faults += n, fn += C(i, 0);
    if (component(i)) n_comp += n;
    if (sensor(i)) n_sens += n;
    for (int j = 1; j < kDiagnosisClasses; ++j) {
      if (i == 0) fp += C(i, j);
      if ((component(i) && sensor(j)) || (sensor(i) && component(j))) mc += C(i, j);
      if (i != j && component(i) && component(j)) iso_c += C(i, j);
      if (i != j && sensor(i) && sensor(j)) iso_s += C(i, j);
    }
  }
  DiagnosisMetrics m;
  m.fp = ratio(fp, c.row_total(0));
  m.fn = ratio(fn, faults);
  m.mc = ratio(mc, faults);
  m.ni = ratio(ni, all);
  m.isolation_component = ratio(iso_c, n_comp);
  m.isolation_sensor = ratio(iso_s, n_sens);
  m.accuracy = ratio(diag, all);
  return m;
}

DiagnosisMetrics sensor_fault_metrics(const ConfusionMatrix& c, int i) {
  EMADIAG_CHECK(sensor(i), "a sensor-fault class");
  const auto C = [&](int a, int b) {
    return c.count[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
  };
  const double n_i = c.row_total(i), n_cf = c.row_total(1) + c.row_total(2);
  DiagnosisMetrics m;
  m.fp = ratio(C(0, i), c.row_total(0));
  m.fn = ratio(C(i, 0), n_i);
  m.mc = ratio(C(i, 1) + C(i, 2) + C(1, i) + C(2, i), n_i + n_cf);
  m.ni = ratio(C(i, kDiagnosisClasses), n_i);
  m.accuracy = ratio(C(i, i), n_i);
  return m;
}

Spread spread(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  const double n = static_cast<double>(v.size());
  for (double x : v) s.mean += x / n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  const double t = v.size() > 1 ? student_t_quantile(0.975, n - 1) : 0.0;
  s.ci_lo = s.mean - t * s.sd / std::sqrt(n);
  s.ci_hi = s.mean + t * s.sd / std::sqrt(n);
  return s;
}

BootstrapFigure bootstrap_figure(double value, std::vector<double> resampled) {
  BootstrapFigure f{value, value, value};
  if (resampled.empty()) return f;
  std::sort(resampled.begin(), resampled.end());
  const auto rank = [&](double p) {  // nearest rank: the smallest value with a share p at or below
    const double n = static_cast<double>(resampled.size());
    return resampled[static_cast<std::size_t>(std::max(1.0, std::ceil(p * n - 1e-9)) - 1)];
  };
  f.lo = rank(0.025);
  f.hi = rank(0.975);
  return f;
}

}  // namespace emadiag

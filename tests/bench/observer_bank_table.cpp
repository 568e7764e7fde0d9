// Runs the observer bank on simulated scenarios (streamed from the simulator, nothing stored) and
// prints, per scenario, the decision and the alarms; with --table, the detection delay and
// false-alarm figures per residual over the 48 fault scenarios as a Markdown table
// (doc/residuals.md). Not a test: the test suite pins a few decisions (test_observer_bank.cpp).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "datasets/scenarios.h"
#include "observers/observer_bank.h"

using namespace emadiag;

namespace {

struct Row {
  Scenario s;
  ObserverBankResult r;
};

/// The residual group a correct decision points to for a scenario's fault ("" when nominal).
std::string expected_decision(const std::string& fault) {
  if (fault == "nominal") return "";
  if (fault == "ball_jam" || fault == "spall") return "screw";
  if (fault.rfind("tc_", 0) == 0) return "temp_nut";
  return fault == "accel_z_scaling" ? "accel_z" : "accel_x";
}

/// Each scenario simulated into a bank (its truth, or the base model for a component fault), two
/// at a time.
std::vector<Row> run_scenarios(const std::vector<Scenario>& chosen,
                               const std::vector<std::string>& extra_faults) {
  std::vector<Row> rows(chosen.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k; (k = next++) < chosen.size();) {
      std::vector<SensorFaultSpec> extra;
      for (const auto& f : extra_faults) extra.push_back(parse_sensor_fault(f, chosen[k].onset_s));
      const TestStandConfig c = scenario_config(chosen[k], 1, {}, extra);
      ObserverBank bank(c.truth.has_effect("ball_jam") || c.truth.has_effect("spall") ? EmaModel()
                                                                                      : c.truth);
      simulate_test_stand(c, bank);
      rows[k] = {chosen[k], bank.result()};
    }
  };
  std::thread t1(work), t2(work);
  t1.join();
  t2.join();
  return rows;
}

/// EMADIAG_DUMP: per residual, its window statistic before the onset (after the calibration) and
/// its largest |z| after.
void print_residual_dump(const Row& row) {
  for (std::size_t k = 0; k < row.r.residuals.size(); ++k) {
    double m = 0, m2 = 0, mx = 0, after = 0;
    int n = 0;
    for (std::size_t w = 0; w < row.r.window_end_s.size(); ++w) {
      const double z = row.r.windows[w][k].mean, t = row.r.window_end_s[w];
      if (t > row.s.onset_s + 1) after = std::max(after, std::abs(z));
      if (t <= 40 || t > row.s.onset_s) continue;
      m += z, m2 += z * z, mx = std::max(mx, std::abs(z)), ++n;
    }
    fmt::print(
        "   {:<14} before onset: mean z {:+.2f} sd {:.2f} max|z| {:.1f}; after: max|z| "
        "{:.1f}\n",
        row.r.residuals[k], m / n, std::sqrt(m2 / n - m * m / n / n), mx, after);
  }
}

/// Per residual: alarms before the onset (false), after it in fault runs (with their delays).
struct AlarmCounts {
  std::map<std::string, std::vector<double>> delays;
  std::map<std::string, int> false_alarms, detections;
};

std::string alarms_of(const Row& row, AlarmCounts& counts) {
  std::string alarms;
  for (const auto& a : row.r.alarms) {
    alarms += fmt::format(" {}@{:.1f}", a.residual, a.first_alarm_s);
    if (a.first_alarm_s <= row.s.onset_s)
      ++counts.false_alarms[a.residual];
    else if (row.s.fault != "nominal") {
      counts.delays[a.residual].push_back(a.first_alarm_s - row.s.onset_s);
      ++counts.detections[a.residual];
    }
  }
  return alarms;
}

/// Windows over the chi-square threshold (single-window exceedances, before the 2-in-a-row rule)
/// in the evaluated nominal time: after the calibration and before the onset.
std::map<std::string, int> exceedances(const std::vector<Row>& rows, int& evaluated) {
  std::map<std::string, int> exceed;
  evaluated = 0;
  const double threshold = std::sqrt(15.136705226623606);  // chi2_1(1 - 1e-4)
  for (const Row& row : rows)
    for (std::size_t w = 0; w < row.r.window_end_s.size(); ++w) {
      const double t = row.r.window_end_s[w];
      if (t <= 40.0 || t > row.s.onset_s) continue;
      ++evaluated;
      for (std::size_t k = 0; k < row.r.residuals.size(); ++k)
        exceed[row.r.residuals[k]] += std::abs(row.r.windows[w][k].mean) > threshold;
    }
  return exceed;
}

std::string median_and_max(std::vector<double> d) {
  std::sort(d.begin(), d.end());
  return d.empty() ? "- | -" : fmt::format("{:.1f} | {:.1f}", d[d.size() / 2], d.back());
}

void print_fault_table(const std::vector<Row>& rows) {
  fmt::print(
      "\nPer fault class (8 conditions each): first alarm of any residual after the onset, and "
      "the decision.\n\n");
  fmt::print("| fault | decisions right | median delay [s] | max delay [s] |\n|---|---|---|---|\n");
  for (const char* fault : kFaultClasses) {
    if (std::string(fault) == "nominal") continue;
    std::vector<double> d;
    int right = 0, n = 0;
    for (const Row& row : rows) {
      if (row.s.fault != fault) continue;
      ++n;
      right += row.r.decision.points_to == expected_decision(row.s.fault);
      for (const auto& a : row.r.alarms)
        if (a.first_alarm_s > row.s.onset_s) {
          d.push_back(a.first_alarm_s - row.s.onset_s);
          break;
        }
    }
    fmt::print("| {} | {}/{} | {} |\n", fault, right, n, median_and_max(d));
  }
}

void print_residual_table(const std::vector<Row>& rows, const AlarmCounts& counts) {
  int evaluated = 0;
  std::map<std::string, int> exceed = exceedances(rows, evaluated);
  fmt::print(
      "\nPer residual, over the 56 runs ({} evaluated nominal windows, 40 s to the onset):\n\n",
      evaluated);
  fmt::print(
      "| residual | fault runs it alarmed in | median delay [s] | max delay [s] | false alarms | "
      "windows over the chi-square threshold |\n|---|---|---|---|---|---|\n");
  for (const auto& name : rows.front().r.residuals) {
    const auto d = counts.delays.find(name);
    const auto count = [](const std::map<std::string, int>& m, const std::string& k) {
      const auto it = m.find(k);
      return it == m.end() ? 0 : it->second;
    };
    fmt::print("| {} | {} | {} | {} | {} ({:.1e} per window) |\n", name,
               count(counts.detections, name),
               median_and_max(d == counts.delays.end() ? std::vector<double>{} : d->second),
               count(counts.false_alarms, name), exceed[name],
               static_cast<double>(exceed[name]) / evaluated);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Scenario> chosen;
  bool table = false;
  std::vector<std::string> extra_faults;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--table"))
      table = true;
    else if (!std::strcmp(argv[a], "--sensor-fault") && a + 1 < argc)
      extra_faults.push_back(argv[++a]);
    else
      chosen.push_back(parse_scenario(argv[a]));
  }
  if (chosen.empty()) chosen = scenario_catalog();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Row> rows = run_scenarios(chosen, extra_faults);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  AlarmCounts counts;
  int correct = 0;
  for (const Row& row : rows) {
    const std::string alarms = alarms_of(row, counts);
    if (std::getenv("EMADIAG_DUMP")) print_residual_dump(row);
    const bool ok = row.r.decision.points_to == expected_decision(row.s.fault);
    correct += ok;
    if (!table)
      fmt::print("{:<38} -> {:<10} {} |{}\n", row.s.name(),
                 row.r.decision.points_to.empty() ? "(none)" : row.r.decision.points_to,
                 ok ? "ok" : "WRONG", alarms);
  }
  fmt::print("{} of {} decisions as expected; {:.1f} s wall on 2 threads\n", correct, rows.size(),
             wall);
  if (table) {
    print_fault_table(rows);
    print_residual_table(rows, counts);
  }
}

// Runs the observer bank on simulated scenarios (streamed from the simulator, nothing stored) and
// prints, per scenario, the decision and the alarms; with --table, the detection delay and
// false-alarm figures per residual over the 48 fault scenarios as a Markdown table
// (doc/residuals.md). Not a test: the test suite pins a few decisions (test_observer_bank.cpp).
#include <fmt/format.h>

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
  struct Row {
    Scenario s;
    ObserverBankResult r;
  };
  std::vector<Row> rows(chosen.size());
  std::atomic<std::size_t> next{0};
  const auto start = std::chrono::steady_clock::now();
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
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::map<std::string, std::vector<double>> delays;
  std::map<std::string, int> false_alarms, detections;
  int correct = 0, faults = 0;
  for (const Row& row : rows) {
    const std::string expected = row.s.fault == "nominal"                              ? ""
                                 : row.s.fault == "ball_jam" || row.s.fault == "spall" ? "screw"
                                 : row.s.fault.rfind("tc_", 0) == 0                    ? "temp_nut"
                                 : row.s.fault == "accel_z_scaling"                    ? "accel_z"
                                                                                       : "accel_x";
    std::string alarms;
    for (const auto& a : row.r.alarms) {
      alarms += fmt::format(" {}@{:.1f}", a.residual, a.first_alarm_s);
      if (a.first_alarm_s <= row.s.onset_s)
        ++false_alarms[a.residual];
      else if (row.s.fault != "nominal") {
        delays[a.residual].push_back(a.first_alarm_s - row.s.onset_s);
        ++detections[a.residual];
      }
    }
    if (std::getenv("EMADIAG_DUMP")) {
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
    const bool ok = row.r.decision.points_to == expected;
    correct += ok;
    faults += 1;
    if (!table)
      fmt::print("{:<38} -> {:<10} {} |{}\n", row.s.name(),
                 row.r.decision.points_to.empty() ? "(none)" : row.r.decision.points_to,
                 ok ? "ok" : "WRONG", alarms);
  }
  fmt::print("{} of {} decisions as expected; {:.1f} s wall on 2 threads\n", correct, faults, wall);
  // Windows over the chi-square threshold (single-window exceedances, before the 2-in-a-row rule)
  // in the evaluated nominal time: after the calibration and before the onset.
  std::map<std::string, int> exceed;
  int evaluated = 0;
  const double threshold = std::sqrt(15.136705226623606);  // chi2_1(1 - 1e-4)
  for (const Row& row : rows)
    for (std::size_t w = 0; w < row.r.window_end_s.size(); ++w) {
      const double t = row.r.window_end_s[w];
      if (t <= 40.0 || t > row.s.onset_s) continue;
      ++evaluated;
      for (std::size_t k = 0; k < row.r.residuals.size(); ++k)
        exceed[row.r.residuals[k]] += std::abs(row.r.windows[w][k].mean) > threshold;
    }
  if (table) {
    fmt::print(
        "\nPer fault class (8 conditions each): first alarm of any residual after the onset, and "
        "the decision.\n\n");
    fmt::print(
        "| fault | decisions right | median delay [s] | max delay [s] |\n|---|---|---|---|\n");
    for (const char* fault : kFaultClasses) {
      if (std::string(fault) == "nominal") continue;
      std::vector<double> d;
      int right = 0, n = 0;
      for (const Row& row : rows) {
        if (row.s.fault != fault) continue;
        ++n;
        const std::string expected = row.s.fault == "ball_jam" || row.s.fault == "spall" ? "screw"
                                     : row.s.fault.rfind("tc_", 0) == 0 ? "temp_nut"
                                     : row.s.fault == "accel_z_scaling" ? "accel_z"
                                                                        : "accel_x";
        right += row.r.decision.points_to == expected;
        for (const auto& a : row.r.alarms)
          if (a.first_alarm_s > row.s.onset_s) {
            d.push_back(a.first_alarm_s - row.s.onset_s);
            break;
          }
      }
      std::sort(d.begin(), d.end());
      fmt::print("| {} | {}/{} | {} | {} |\n", fault, right, n,
                 d.empty() ? "-" : fmt::format("{:.1f}", d[d.size() / 2]),
                 d.empty() ? "-" : fmt::format("{:.1f}", d.back()));
    }
    fmt::print(
        "\nPer residual, over the 56 runs ({} evaluated nominal windows, 40 s to the onset):\n\n",
        evaluated);
    fmt::print(
        "| residual | fault runs it alarmed in | median delay [s] | max delay [s] | false alarms | "
        "windows over the chi-square threshold |\n|---|---|---|---|---|---|\n");
    for (const auto& name : rows.front().r.residuals) {
      auto d = delays[name];
      std::sort(d.begin(), d.end());
      fmt::print("| {} | {} | {} | {} | {} | {} ({:.1e} per window) |\n", name, detections[name],
                 d.empty() ? "-" : fmt::format("{:.1f}", d[d.size() / 2]),
                 d.empty() ? "-" : fmt::format("{:.1f}", d.back()), false_alarms[name],
                 exceed[name], static_cast<double>(exceed[name]) / evaluated);
    }
  }
  if (false) {
    fmt::print(
        "| residual | fault scenarios detected (after onset) | median delay [s] | max delay [s] | "
        "false alarms (before onset, of {} runs) |\n|---|---|---|---|---|\n",
        rows.size());
    for (const auto& name : rows.front().r.residuals) {
      auto d = delays[name];
      std::sort(d.begin(), d.end());
      fmt::print("| {} | {} | {} | {} | {} |\n", name, detections[name],
                 d.empty() ? "-" : fmt::format("{:.1f}", d[d.size() / 2]),
                 d.empty() ? "-" : fmt::format("{:.1f}", d.back()), false_alarms[name]);
    }
  }
}

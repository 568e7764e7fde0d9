#pragma once
// The workbench's report: one self-contained HTML page (inline SVG, no script, no network) with
// measured vs model, the residuals, the residual by regime and over time, the candidate ranking of
// explain, and — given the model before a change — the before/after view of fit and residuals.
#include <optional>
#include <string>

#include "workbench/explain.h"

namespace emadiag {

struct WorkbenchReport {
  std::string title;
  const Comparison* now = nullptr;           ///< required
  const Comparison* before = nullptr;        ///< the previous model on the same data, if any
  const Explanation* explanation = nullptr;  ///< explain's ranking, if any
};

/// Writes DIR/report.html (whole or not at all).
void write_workbench_report(const WorkbenchReport& report, const std::string& dir);

}  // namespace emadiag

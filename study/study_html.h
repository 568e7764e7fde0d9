#pragma once
// The study's report as one self-contained HTML page (inline CSS and SVG; no script, no network).
#include <string>

#include "study/study.h"

namespace emadiag {

std::string study_report_html(const StudyResult& result);

}  // namespace emadiag

#include "study/study_html.h"

namespace emadiag {

std::string study_report_html(const StudyResult&) { return "<!doctype html><html></html>\n"; }

}  // namespace emadiag

#pragma once
// The study's headline figures as Markdown (DIR/summary.md): what it ran on, then per split and
// model the two ensembles' committees (FP, FN, MC, NI with their 95 % bootstrap intervals) and
// the model's held-out fit. doc/study.md's tables are this file, written by the study itself
// (scripts/doc-tables.sh).
#include <string>

#include "study/study.h"

namespace emadiag {

std::string study_markdown(const StudyResult& result);

}  // namespace emadiag

// The evaluation report as text (for a person) and as JSON (for scripts).
#pragma once

#include <fastrack/evaluate/evaluation.hpp>

#include <ostream>
#include <vector>

namespace fastrack::evaluate {

void write_text(const EvaluationReport& report, std::ostream& out);
/// One JSON object per report.
void write_json(const EvaluationReport& report, std::ostream& out);

} // namespace fastrack::evaluate

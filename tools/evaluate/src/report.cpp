// Text and JSON forms of an EvaluationReport (report.hpp).
#include <fastrack/evaluate/report.hpp>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace fastrack::evaluate {

namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::isfinite(v) ? v : 0.0);
  return buf;
}

/// v rounded to `decimals` (the JSON's figures carry no more than the text's); not a
/// number as 0, as `fixed` prints it.
double rounded(double v, int decimals) {
  if (!std::isfinite(v)) {
    return 0.0;
  }
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) {
    out += (out.empty() ? "" : " ") + s;
  }
  return out.empty() ? "(none)" : out;
}

/// A time in seconds as few digits as it needs: 10, 5, 2.5.
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

} // namespace

void write_text(const EvaluationReport& r, std::ostream& out) {
  out << "session " << r.session.string() << "\n";
  out << "tracker " << r.tracker;
  if (r.particles > 0) {
    out << " (" << r.particles << " particles)";
  }
  out << ", init " << r.init << "\n";
  out << "samples " << r.samples << " IMU, " << r.positions << " positions; "
      << fixed(r.ns_per_sample, 0) << " ns per IMU sample\n";
  if (!r.scored) {
    out << "no truth.csv: tracked, not scored\n";
    return;
  }
  out << "orientation over " << r.scored_samples << " samples (" << r.scored_rule << "):\n";
  out << "  total       RMSE " << fixed(r.total.rmse_deg, 3) << " deg, max "
      << fixed(r.total.max_deg, 2) << " deg\n";
  out << "  heading     RMSE " << fixed(r.heading.rmse_deg, 3) << " deg, max "
      << fixed(r.heading.max_deg, 2) << " deg\n";
  out << "  inclination RMSE " << fixed(r.inclination.rmse_deg, 3) << " deg, max "
      << fixed(r.inclination.max_deg, 2) << " deg\n";
  out << "  after the first " << seconds_text(r.settle_s) << " s of motion: RMSE "
      << fixed(r.total_after_settle.rmse_deg, 3) << " deg over " << r.settled_samples
      << " samples\n";
  out << "tip RMSE " << fixed(r.tip_rmse_mm, 1) << " mm\n";
  if (!r.tip_at_bolts.empty()) {
    out << "tip error at bolt contacts (mm):\n  bolt      time(s)      x      y      z  total\n";
    for (const auto& c : r.tip_at_bolts) {
      char line[160];
      std::snprintf(line, sizeof line, "  %-8s %8.2f %6.1f %6.1f %6.1f %6.1f\n", c.bolt.c_str(),
                    c.t, c.error_mm.x(), c.error_mm.y(), c.error_mm.z(), c.error_total_mm);
      out << line;
    }
  }
  out << "fastened sequence: truth " << joined(r.sequence_truth) << "; identified "
      << joined(r.sequence_identified) << " -> " << (r.sequence_correct ? "correct" : "WRONG")
      << (r.extra_fastenings > 0 ? " (" + std::to_string(r.extra_fastenings) + " extra)" : "")
      << (r.tool_events > 0 ? "; " + std::to_string(r.tool_events) + " tool.log events fed" : "")
      << "\n";
  for (const auto& a : r.attempts) {
    out << "attempt " << a.attempt << " at " << (a.bolt.empty() ? "-" : a.bolt) << " t "
        << fixed(a.t, 2) << " s: tip " << (a.tip_at_bolt ? "at" : "NOT at") << " the bolt ("
        << fixed(a.error_mm, 1) << " mm)" << (a.unambiguous ? ", unambiguous" : "")
        << (a.track_valid ? "" : ", track NOT valid") << "\n";
  }
  out << "track not valid in " << r.invalid_samples << " of " << r.samples
      << " IMU samples; valid but more than " << fixed(EvaluationReport::kWrongDeg, 0)
      << " deg wrong in " << r.valid_wrong_samples << "\n";
}

void write_json(const EvaluationReport& r, std::ostream& out) {
  nlohmann::ordered_json j;
  j["session"] = r.session.string();
  j["tracker"] = r.tracker;
  j["particles"] = r.particles;
  j["init"] = r.init;
  j["scored"] = r.scored;
  j["samples"] = r.samples;
  j["positions"] = r.positions;
  j["ns_per_sample"] = rounded(r.ns_per_sample, 1);
  j["invalid_samples"] = r.invalid_samples;
  j["tool_events"] = r.tool_events;
  if (r.scored) {
    j["scored_rule"] = r.scored_rule;
    j["scored_samples"] = r.scored_samples;
    j["orientation_rmse_deg"] = rounded(r.total.rmse_deg, 4);
    j["orientation_max_deg"] = rounded(r.total.max_deg, 4);
    j["heading_rmse_deg"] = rounded(r.heading.rmse_deg, 4);
    j["heading_max_deg"] = rounded(r.heading.max_deg, 4);
    j["inclination_rmse_deg"] = rounded(r.inclination.rmse_deg, 4);
    j["inclination_max_deg"] = rounded(r.inclination.max_deg, 4);
    j["orientation_rmse_after_" + seconds_text(r.settle_s) + "s_deg"] =
        rounded(r.total_after_settle.rmse_deg, 4);
    j["tip_rmse_mm"] = rounded(r.tip_rmse_mm, 2);
    auto& contacts = j["tip_at_bolts"] = nlohmann::ordered_json::array();
    for (const auto& c : r.tip_at_bolts) {
      contacts.push_back(
          {{"bolt", c.bolt},
           {"t", rounded(c.t, 4)},
           {"err_mm", rounded(c.error_total_mm, 2)},
           {"err_xyz_mm",
            {rounded(c.error_mm.x(), 2), rounded(c.error_mm.y(), 2), rounded(c.error_mm.z(), 2)}}});
    }
    j["sequence_truth"] = r.sequence_truth;
    j["sequence_identified"] = r.sequence_identified;
    j["sequence_correct"] = r.sequence_correct;
    j["extra_fastenings"] = r.extra_fastenings;
    auto& attempts = j["attempts"] = nlohmann::ordered_json::array();
    for (const auto& a : r.attempts) {
      attempts.push_back({{"attempt", a.attempt},
                          {"bolt", a.bolt},
                          {"t", rounded(a.t, 4)},
                          {"tip_at_bolt", a.tip_at_bolt},
                          {"unambiguous", a.unambiguous},
                          {"track_valid", a.track_valid},
                          {"err_mm", rounded(a.error_mm, 2)}});
    }
    j["valid_wrong_samples"] = r.valid_wrong_samples;
  } else {
    j["sequence_identified"] = r.sequence_identified;
  }
  // A path or name that is not UTF-8 becomes U+FFFD rather than an exception.
  out << j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
}

} // namespace fastrack::evaluate

// evaluate_session (evaluation.hpp): merge the session's IMU and balancer
// samples in time order, feed the tracker, score each IMU sample against its
// truth.csv row (one row per sample, in packet order — wire.md §4).
#include <fastrack/config/station.hpp>
#include <fastrack/config/station_model.hpp>
#include <fastrack/evaluate/evaluation.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/session_error.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/session/tool_log.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace fastrack::evaluate {

namespace {

const char* init_name(InitChoice c) {
  switch (c) {
  case InitChoice::Station:
    return "station";
  case InitChoice::Holder:
    return "holder";
  case InitChoice::Truth:
    return "truth";
  case InitChoice::Unknown:
    return "unknown";
  }
  return "?";
}

/// Orientation and tip errors over one set of truth rows.
struct RowScore {
  OrientationScore orientation;
  double tip_sq = 0.0;
  long tip_n = 0;
  void add(const TrackState& s, const session::TruthRow& row) {
    orientation.add(to_eigen(s.orientation), to_eigen(*row.orientation));
    if (row.tip) {
      tip_sq += (to_eigen(s.tip) - to_eigen(*row.tip)).squaredNorm();
      ++tip_n;
    }
  }
  double tip_rmse_mm() const {
    return tip_n > 0 ? 1e3 * std::sqrt(tip_sq / static_cast<double>(tip_n)) : 0.0;
  }
};

/// The first truth row with an orientation (and its position, if any).
std::optional<session::TruthRow> first_valid_truth(const std::filesystem::path& path) {
  session::TruthReader reader(path);
  session::TruthRow row;
  while (reader.next(row)) {
    if (row.orientation) {
      return row;
    }
  }
  return std::nullopt;
}

class Scorer {
public:
  Scorer(const config::Station& station, double settle_s)
      : station_(station)
      , settle_s_(settle_s) {}

  void add(const session::TruthRow& row, const TrackState& now, const TrackState& before) {
    const bool moving = row.state == "moving";
    if (row.orientation) {
      all_.add(now, row);
      if (now.valid &&
          fusion::orientation_error(to_eigen(now.orientation), to_eigen(*row.orientation)).total >
              EvaluationReport::kWrongDeg * std::numbers::pi / 180.0) {
        ++valid_wrong_;
      }
      if (moving) {
        moving_.add(now, row);
        if (!t_motion_) {
          t_motion_ = row.t;
        }
      }
      if (t_motion_ && seconds(row.t - *t_motion_) > settle_s_ && (moving || !any_moving())) {
        settled_.add(to_eigen(now.orientation), to_eigen(*row.orientation));
      }
    }
    contacts(row, now);
    fastened(row);
    attempts(row, before);
    previous_bolt_ = row.bolt;
    previous_state_ = row.state;
    previous_attempt_ = row.attempt;
  }

  void finish(EvaluationReport& r) {
    close_contact();
    const RowScore& s = any_moving() ? moving_ : all_;
    r.scored_rule = any_moving() ? "truth rows with state 'moving'"
                                 : "every truth row with an orientation (no 'moving' rows)";
    r.total = s.orientation.total();
    r.heading = s.orientation.heading();
    r.inclination = s.orientation.inclination();
    r.scored_samples = s.orientation.samples();
    r.tip_rmse_mm = s.tip_rmse_mm();
    r.total_after_settle = settled_.total();
    r.settled_samples = settled_.samples();
    r.sequence_truth = sequence_;
    r.tip_at_bolts = contacts_;
    r.attempts = attempts_;
    r.valid_wrong_samples = valid_wrong_;
  }

private:
  bool any_moving() const { return moving_.orientation.samples() > 0; }

  void record_contact(const session::TruthRow& row, const TrackState& s) {
    TipAtBolt c;
    c.bolt = row.bolt;
    c.t = seconds(row.t);
    Eigen::Vector3d truth_tip = to_eigen(row.tip.value_or(Vec3{}));
    if (!row.tip) {
      const int b = station_.bolt_index(row.bolt);
      if (b >= 0) {
        const auto& p = station_.bolts[static_cast<std::size_t>(b)].position;
        truth_tip = Eigen::Vector3d(p[0], p[1], p[2]);
      }
    }
    c.error_mm = 1e3 * (to_eigen(s.tip) - truth_tip);
    c.error_total_mm = c.error_mm.norm();
    contacts_.push_back(c);
  }

  void close_contact() {
    if (contact_pending_) {
      contacts_.push_back(pending_contact_);
      contact_pending_ = false;
    }
  }

  void contacts(const session::TruthRow& row, const TrackState& s) {
    // One entry per contact: at the first fastening row of the contact, else its first row.
    if (row.bolt != previous_bolt_) {
      close_contact();
      if (!row.bolt.empty()) {
        record_contact(row, s);
        pending_contact_ = contacts_.back();
        contacts_.pop_back();
        contact_pending_ = true;
      }
    }
    if (contact_pending_ && row.state == "fastening") {
      record_contact(row, s);
      contact_pending_ = false;
    }
  }

  void fastened(const session::TruthRow& row) {
    const bool starts = row.state == "fastening" && !row.bolt.empty() &&
                        (previous_state_ != "fastening" || previous_bolt_ != row.bolt);
    if (starts) {
      sequence_.push_back(row.bolt);
    }
  }

  void check_attempt(AttemptCheck& a, const session::TruthRow& row, const TrackState& before) {
    a.t = seconds(row.t);
    a.bolt = row.bolt;
    const int b = station_.bolt_index(row.bolt);
    a.tip_at_bolt = false;
    a.unambiguous = false;
    a.error_mm = 0.0;
    a.track_valid = before.valid;
    if (b < 0) {
      return;
    }
    const auto& bolt = station_.bolts[static_cast<std::size_t>(b)];
    const Eigen::Vector3d pos(bolt.position[0], bolt.position[1], bolt.position[2]);
    a.error_mm = 1e3 * (to_eigen(before.tip) - pos).norm();
    a.tip_at_bolt = (to_eigen(before.tip) - pos).norm() <= bolt.tolerance.radius;
    a.unambiguous = a.tip_at_bolt;
    for (const auto& h : before.hypotheses) {
      a.unambiguous = a.unambiguous && h.tip_bolt == b;
    }
  }

  void attempts(const session::TruthRow& row, const TrackState& before) {
    if (!row.attempt) {
      return;
    }
    if (row.attempt != previous_attempt_) {
      AttemptCheck a;
      a.attempt = *row.attempt;
      check_attempt(a, row, before);
      attempts_.push_back(a);
      attempt_rundown_seen_ = false;
    }
    if (!attempt_rundown_seen_ && row.state == "fastening" && !attempts_.empty()) {
      // "Before the rundown began": the tracker's state one sample earlier.
      check_attempt(attempts_.back(), row, before);
      attempt_rundown_seen_ = true;
    }
  }

  const config::Station& station_;
  double settle_s_;
  RowScore all_;
  RowScore moving_;
  OrientationScore settled_;
  std::optional<TimeNs> t_motion_;
  std::string previous_bolt_;
  std::string previous_state_;
  std::optional<int> previous_attempt_;
  std::vector<TipAtBolt> contacts_;
  TipAtBolt pending_contact_;
  bool contact_pending_ = false;
  std::vector<std::string> sequence_;
  std::vector<AttemptCheck> attempts_;
  bool attempt_rundown_seen_ = false;
  long valid_wrong_ = 0;
};

void write_trace_row(std::ofstream& out, const TrackState& s, TimeNs t) {
  char line[320];
  const int n = std::snprintf(
      line, sizeof line, "%.6f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", seconds(t),
      s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z(), s.position.x(),
      s.position.y(), s.position.z(), s.tip.x(), s.tip.y(), s.tip.z());
  out.write(line, n);
}

} // namespace

EvaluationReport evaluate_session(const std::filesystem::path& dir,
                                  const EvaluationOptions& options) {
  const session::SessionFiles files = session::locate(dir);
  const config::Station station = config::load_station(files.station);
  const fusion::StationModel model = config::to_station_model(station);
  fusion::TrackerOptions tracker_options;
  tracker_options.particles = options.particles;
  tracker_options.seed = options.seed;
  tracker_options.use_magnetometer =
      options.use_magnetometer.value_or(station.tracker.use_magnetometer);
  auto tracker = fusion::make_tracker(options.tracker, model, tracker_options);

  EvaluationReport report;
  report.session = dir;
  report.tracker = options.tracker;
  report.particles = options.tracker == "kfpf" ? options.particles : 0;
  const InitChoice init_choice = options.init != InitChoice::Station ? options.init
                                 : station.tool.holder               ? InitChoice::Holder
                                                                     : InitChoice::Unknown;
  report.init = init_name(init_choice);
  report.scored = files.truth_csv.has_value();
  report.settle_s = options.settle_s;

  fusion::TrackerInit init;
  switch (init_choice) {
  case InitChoice::Station: // resolved above
  case InitChoice::Holder:
    init.mode = fusion::InitMode::Holder;
    break;
  case InitChoice::Unknown:
    init.mode = fusion::InitMode::Unknown;
    break;
  case InitChoice::Truth: {
    if (!files.truth_csv) {
      throw std::invalid_argument(dir.string() + ": --init truth needs truth.csv");
    }
    const auto row = first_valid_truth(*files.truth_csv);
    if (!row) {
      throw session::SessionError(*files.truth_csv, 0, "no row has an orientation (--init truth)");
    }
    init.mode = fusion::InitMode::Known;
    init.orientation = to_eigen(*row->orientation);
    if (row->position) {
      init.position = to_eigen(*row->position);
    }
    break;
  }
  }
  tracker->reset(init);

  session::SessionImuOptions imu_options;
  imu_options.wire_time = gx2::wire_time_ns(station.imu.packet == "C2" ? 31 : 43, station.imu.baud);
  session::SessionImuStream imu(files.imu_log, imu_options);
  session::SessionPositionStream balancer(files.can_log, session::balancer_geometry(station));
  std::optional<session::TruthReader> truth;
  if (files.truth_csv) {
    truth.emplace(*files.truth_csv);
  }
  std::ofstream trace;
  if (options.trace) {
    trace.open(*options.trace);
    if (!trace) {
      throw std::runtime_error(options.trace->string() + ": cannot create the trace file");
    }
    trace << "t,qw,qx,qy,qz,px,py,pz,tipx,tipy,tipz\n";
  }

  Scorer scorer(station, options.settle_s);
  std::vector<fusion::BoltEvent> events;
  std::vector<BoltIndex> identified;
  TrackState before;
  session::TruthRow row;
  bool truth_left = truth.has_value();
  using Clock = std::chrono::steady_clock;
  Clock::duration busy{0};
  ImuSample sample;
  PositionSample position;
  bool have_position = balancer.next(position);
  // The tool controller's reports, in time order with the samples (wire.md §4 tool.log).
  std::optional<session::ToolLogReader> tool_log;
  if (files.tool_log && options.tool_events) {
    tool_log.emplace(*files.tool_log);
  }
  session::ToolLogRecord tool_record;
  bool have_tool = tool_log && tool_log->next(tool_record);
  const auto bolt_of = [&](const std::string& id) { return station.bolt_index(id); };
  std::optional<TimeNs> t_start; // --start-at: the restart's time on the session clock
  while (imu.next(sample)) {
    if (!t_start) {
      t_start = sample.t + from_seconds(options.start_at_s);
    }
    const bool started = sample.t >= *t_start;
    const auto t0 = Clock::now();
    while (have_tool && tool_record.t <= sample.t) {
      const auto e = session::to_run_event(tool_record, bolt_of);
      if (e && started) {
        tracker->update_tool(*e);
        ++report.tool_events;
      }
      have_tool = tool_log->next(tool_record);
    }
    while (have_position && position.t <= sample.t) {
      if (position.valid && started) {
        tracker->update_position(position);
        ++report.positions;
      }
      have_position = balancer.next(position);
    }
    if (!started) {
      // Before the restart: the process was not running. Its truth rows are not scored.
      if (truth_left) {
        truth_left = truth->next(row);
      }
      continue;
    }
    tracker->update_imu(sample);
    busy += Clock::now() - t0;
    ++report.samples;
    if (!tracker->state().valid) {
      ++report.invalid_samples;
    }
    tracker->take_events(events);
    for (const auto& e : events) {
      const auto index = static_cast<std::size_t>(e.fastening_index);
      if (identified.size() <= index) {
        identified.resize(index + 1, kNoBolt);
      }
      identified[index] = e.bolt;
    }
    events.clear();
    const TrackState& now = tracker->state();
    if (truth_left) {
      truth_left = truth->next(row);
      if (truth_left) {
        scorer.add(row, now, before);
      }
    }
    if (trace.is_open()) {
      write_trace_row(trace, now, sample.t);
    }
    before = now;
  }
  if (report.samples > 0) {
    report.ns_per_sample =
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(busy).count()) /
        static_cast<double>(report.samples);
  }
  for (BoltIndex b : identified) {
    report.sequence_identified.push_back(b >= 0 &&
                                                 static_cast<std::size_t>(b) < station.bolts.size()
                                             ? station.bolts[static_cast<std::size_t>(b)].id
                                             : std::string("-"));
  }
  if (truth) {
    scorer.finish(report);
    report.sequence_correct = report.sequence_identified == report.sequence_truth;
    report.extra_fastenings =
        std::max<long>(0, static_cast<long>(report.sequence_identified.size()) -
                              static_cast<long>(report.sequence_truth.size()));
  }
  return report;
}

} // namespace fastrack::evaluate

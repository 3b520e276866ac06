// stationd's side of the operator's page ([hmi]): the server runs on its own thread;
// the loop hands it a snapshot every hmi_period_ms (latest wins, never waits) and
// takes the page's commands, already checked for their session and role, the way
// the status socket's commands come: posted onto the loop, through
// on_operator_command().
#include "station_daemon.hpp"

#include <fastrack/core/host_clock.hpp>
#include <fastrack/interlock/describe.hpp>
#include <fastrack/teach/teach_run.hpp>

#include <boost/asio/post.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace fastrack::controller {

namespace asio = boost::asio;

void StationDaemon::start_hmi() {
  const config::HmiConfig& c = *station_.hmi;
  hmi::HmiServerParams p;
  p.listen = c.listen;
  p.allow_remote = c.allow_remote;
  p.web_root = options_.hmi_web.empty() ? hmi::default_web_root() : options_.hmi_web;
  if (!c.image.empty()) {
    const std::filesystem::path image(c.image);
    p.image = image.is_absolute() ? image : station_.source.parent_path() / image;
  }
  p.origins = c.origins;
  p.pin_hash = c.supervisor_pin_hash;
  p.layout_json = hmi::layout_json(station_);
  hmi_ = std::make_unique<hmi::HmiServer>(std::move(p), [this](const hmi::HmiCommand& command) {
    // On the HMI thread: the loop owns the interlock.
    asio::post(io_, [this, command] {
      if (!stopping_) {
        on_operator_command(command.line, command.who);
      }
    });
  });
  hmi_->start();
  log_line("hmi: serving the operator's page on http://" + c.listen.substr(0, c.listen.rfind(':')) +
           ":" + std::to_string(hmi_->port()) + "/");
  arm_hmi();
}

void StationDaemon::arm_hmi() {
  hmi_timer_.expires_after(
      std::chrono::microseconds(static_cast<std::int64_t>(options_.hmi_period_ms * 1e3)));
  hmi_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_ || !hmi_) {
      return;
    }
    hmi_->publish(hmi_snapshot());
    arm_hmi();
  });
}

void StationDaemon::set_part_id(const std::string& part) {
  if (cycle_id_) {
    part_id_ = part;
    journal_.set_part_id(*cycle_id_, part);
    if (tool_) {
      tool_->select_part(part); // Open Protocol: MID 0050 before the next Pset
    }
    log_line("part id " + part + " for cycle " + std::to_string(*cycle_id_));
  } else {
    next_part_id_ = part;
    log_line("part id " + part + " for the next cycle");
  }
}

std::string StationDaemon::teach_next() const {
  if (!teach_reteach_.empty()) {
    return teach_reteach_;
  }
  return taught_.size() < teach_ids_.size() ? teach_ids_[taught_.size()] : std::string();
}

void StationDaemon::start_teaching(const teach::TeachParams& params) {
  std::optional<Eigen::Vector3d> holder;
  if (station_.tool.holder) {
    const auto& t = station_.tool.holder->tip;
    holder = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  teacher_.emplace(params, holder);
}

void StationDaemon::teach_command(const std::string& verb, const std::string& argument) {
  teach::TeachParams params;
  params.gravity = station_.gravity;
  if (verb == "teach-start") {
    if (interlock_.status().cycle_active) {
      handle(interlock_.update_command(interlock::OperatorCommand::CycleStop, host_clock::now()));
    }
    teach_ids_.clear();
    std::stringstream ids(argument);
    for (std::string id; std::getline(ids, id, ',');) {
      if (!id.empty()) {
        teach_ids_.push_back(id);
      }
    }
    if (teach_ids_.empty()) {
      teach_ids_ = station_.sequence;
    }
    if (teach_ids_.empty()) {
      for (const auto& b : station_.bolts) {
        teach_ids_.push_back(b.id);
      }
    }
    taught_.clear();
    teach_reteach_.clear();
    start_teaching(params);
    teach_message_ = "teach-in: put the tip on " + teach_next() + " and hold still";
    if (station_.tool.holder) {
      // The holds' tilt comes from the accelerometer, its offset from a rest in the holder.
      teach_message_ += " (start from the holder: resting there measures the accelerometer)";
    }
  } else if (verb == "teach-bolt") {
    if (station_.bolt_index(argument) < 0 &&
        std::find(teach_ids_.begin(), teach_ids_.end(), argument) == teach_ids_.end()) {
      teach_message_ = "no bolt \"" + argument + "\" to re-teach";
      return;
    }
    if (!teacher_) {
      start_teaching(params);
    }
    teacher_->rearm();
    teach_reteach_ = argument;
    teach_message_ = "re-teach: put the tip on " + argument + " and hold still";
  } else if (verb == "teach-save") {
    if (taught_.empty()) {
      teach_message_ = "nothing taught yet";
      return;
    }
    config::Bolt defaults;
    defaults.torque_nm = 10.0;
    // Every bolt taught: the new file has them in teach order; else only those move.
    config::Station out;
    try {
      out = taught_.size() >= teach_ids_.size() ? teach::taught_station(station_, taught_, defaults)
                                                : teach::reteach(station_, taught_);
    } catch (const std::invalid_argument& e) {
      teach_message_ = e.what();
      return;
    }
    std::filesystem::path file = station_.source;
    file = file.parent_path() / (file.stem().string() + ".taught.toml");
    std::ofstream f(file, std::ios::binary | std::ios::trunc);
    f << config::format_station(out);
    f.close();
    teach_message_ = f ? "saved " + std::to_string(taught_.size()) + " bolt(s) to " +
                             file.string() + " (restart stationd with it)"
                       : "cannot write " + file.string();
    log_line("teach-in: " + teach_message_);
  } else if (verb == "teach-stop") {
    teacher_.reset();
    teach_reteach_.clear();
    teach_message_ = "teach-in stopped";
  }
}

void StationDaemon::teach_sample(const ImuSample& sample) {
  // The specific force in the tool frame: each hold's tilt from the accelerometer
  // (with its offset from a rest in the holder; teach/bolt_teacher.hpp).
  const auto& m = station_.imu.mounting;
  const Eigen::Quaterniond imu_to_tool(m[0], m[1], m[2], m[3]);
  const auto taught =
      teacher_->update(teach_tracker_->state(),
                       imu_to_tool.normalized() * imu_correction_.accel(to_eigen(sample.accel)));
  if (!taught) {
    return;
  }
  const std::string id = teach_next();
  if (id.empty()) {
    return; // every bolt taught: waiting for save, or a re-teach
  }
  teach::NamedBolt named{id, *taught};
  const auto same = std::find_if(taught_.begin(), taught_.end(),
                                 [&](const teach::NamedBolt& n) { return n.id == id; });
  if (same != taught_.end()) {
    *same = named;
  } else {
    taught_.push_back(named);
  }
  teach_reteach_.clear();
  teach_message_ = teach::describe(named, &station_);
  log_line("teach-in: " + teach_message_);
  if (const std::string next = teach_next(); !next.empty()) {
    teach_message_ += "; next: " + next;
  }
}

int StationDaemon::restore_results(std::int64_t cycle, int due_position) {
  int due_noks = 0;
  for (const journal::FasteningRecord& f : journal_.fastenings(cycle)) {
    hmi::ResultView r;
    r.valid = true;
    r.bolt = f.bolt;
    r.ok = f.ok;
    r.torque_nm = static_cast<double>(f.final_torque_cnm) / 100.0;
    r.target_nm = static_cast<double>(f.torque_target_cnm) / 100.0;
    r.angle_deg = static_cast<double>(f.final_angle_ddeg) / 10.0;
    r.pset = f.pset;
    r.attempt = f.attempt;
    board_.restore(f.sequence_index, station_.bolt_index(f.bolt), r);
    due_noks += !f.ok && f.sequence_index == due_position ? 1 : 0;
  }
  return due_noks;
}

hmi::Snapshot StationDaemon::hmi_snapshot() {
  const StationStatus st = status();
  const interlock::InterlockStatus is = interlock_.status();
  hmi::Snapshot s;
  s.seq = ++hmi_seq_;
  s.station = st.station;
  s.uptime_s = st.uptime_s;
  s.cycle_active = st.cycle_active;
  s.cycle_id = st.cycle_id;
  s.part_id = part_id_;
  s.next_part_id = next_part_id_;
  s.sequence_index = st.sequence_index;
  s.sequence_length = st.sequence_length;
  s.bolts_done = st.bolts_done;
  s.due_bolt = st.due_bolt;
  if (is.due_bolt >= 0) {
    const config::Bolt& due = station_.bolts[static_cast<std::size_t>(is.due_bolt)];
    s.due_torque_nm = due.torque_nm;
    s.due_pset = due.pset;
  }
  s.enabled = st.enabled;
  s.disable_reason = st.disable_reason;
  s.tip = {st.tip.x(), st.tip.y(), st.tip.z()};
  s.tip_sigma_mm = st.tip_sigma_mm;
  s.tip_valid = st.tracker_valid;
  s.bolt_at = st.bolt_at;
  s.imu = {st.imu_streaming && (st.faults & interlock::bit(interlock::FaultKind::ImuStale)) == 0,
           st.imu_age_ms};
  s.balancer = {st.balancer_valid &&
                    (st.faults & interlock::bit(interlock::FaultKind::BalancerStale)) == 0,
                st.balancer_age_ms};
  s.tool = {st.tool_link_up &&
                (st.faults & (interlock::bit(interlock::FaultKind::ToolLinkStale) |
                              interlock::bit(interlock::FaultKind::ToolLinkError))) == 0,
            st.tool_age_ms};
  s.faults = st.fault_text;
  s.alarm = st.alarm;
  board_.fill(s, interlock_.done(), is.cycle_active ? is.sequence_index : -1, host_clock::now());
  s.teach.active = teacher_.has_value();
  s.teach.waiting_for = teacher_ ? teach_next() : std::string();
  s.teach.still_s = teacher_ ? teacher_->still_s() : 0.0;
  s.teach.message = teach_message_;
  for (const auto& n : taught_) {
    s.teach.taught.push_back(
        hmi::TaughtView{n.id,
                        {n.taught.position.x(), n.taught.position.y(), n.taught.position.z()},
                        {n.taught.axis.x(), n.taught.axis.y(), n.taught.axis.z()},
                        n.taught.spread_m * 1e3,
                        n.taught.samples});
  }
  return s;
}

} // namespace fastrack::controller

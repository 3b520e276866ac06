#include "station_daemon.hpp"

#include "tool_event_adapter.hpp"

#include <fastrack/balancer/balancer_station.hpp>
#include <fastrack/config/station_model.hpp>
#include <fastrack/controller/realtime.hpp>
#include <fastrack/core/host_clock.hpp>
#include <fastrack/gx2/gx2_station.hpp>
#include <fastrack/interlock/describe.hpp>
#include <fastrack/journal/interlock_records.hpp>

#include <boost/asio/post.hpp>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <type_traits>
#include <utility>

namespace fastrack::controller {

namespace asio = boost::asio;

namespace {

// A period of the daemon's own timers, given in host-clock (session) time, as
// the steady-clock wait Asio needs: under a replay's time scale the watchdog
// and the status line keep their session-time meaning.
std::chrono::nanoseconds session_ms_to_real(double ms) {
  return host_clock::to_real(static_cast<TimeNs>(ms * 1e6));
}

gx2::Gx2DriverParams imu_params(const config::Station& station, const DaemonOptions& o) {
  gx2::Gx2DriverParams p = gx2::gx2_driver_params(station);
  if (!o.imu_port.empty()) {
    p.port = o.imu_port;
  }
  return p;
}

balancer::BalancerNodeParams balancer_params(const config::Station& station,
                                             const DaemonOptions& o) {
  balancer::BalancerNodeParams p = balancer::balancer_node_params(station);
  if (!o.can.empty()) {
    p.can = o.can;
  }
  p.sync_producer = p.sync_producer && o.sync_producer;
  return p;
}

toolctl::ToolControllerParams tool_params(const config::Station& station, const DaemonOptions& o) {
  toolctl::ToolControllerParams p = toolctl::params_from_station(station);
  if (!o.tool.empty()) {
    p.endpoint = o.tool;
  }
  return p;
}

std::unique_ptr<fusion::Tracker> build_tracker(const config::Station& station,
                                               const DaemonOptions& o) {
  // A cycle starts with the tool taken from its holder: a known pose (thesis §4.4.2).
  return config::make_station_tracker(station, o.tracker, o.particles);
}

std::string fault_names(std::uint32_t faults) {
  std::string out;
  for (int i = 0; i < interlock::kFaultKinds; ++i) {
    const auto kind = static_cast<interlock::FaultKind>(1u << i);
    if ((faults & interlock::bit(kind)) != 0) {
      out += (out.empty() ? "" : ",");
      out += interlock::to_string(kind);
    }
  }
  return out;
}

} // namespace

StationDaemon::StationDaemon(asio::io_context& io, config::Station station, DaemonOptions options,
                             std::ostream& log)
    : io_(io)
    , station_(std::move(station))
    , options_(std::move(options))
    , log_(log)
    , log_writer_(log)
    , tracker_(build_tracker(station_, options_))
    , teach_tracker_(teach::teach_tracker(station_, options_.tracker, options_.particles))
    , interlock_(station_)
    , journal_(options_.journal, journal::JournalOptions{station_.plant.has_value()},
               [this](const std::string& what) {
                 asio::post(io_, [this, what] { log_line("journal: write failed: " + what); });
               })
    , board_(station_)
    , hmi_timer_(io)
    , latency_(4096, host_clock::time_scale())
    , watchdog_timer_(io)
    , status_timer_(io)
    , signals_(io, SIGINT, SIGTERM) {
  bolt_events_.reserve(16);
}

StationDaemon::~StationDaemon() = default;

void StationDaemon::start() {
  started_at_ = host_clock::now();
  if (options_.record) {
    recorder_.emplace(*options_.record, station_,
                      can_log_iface(options_.can.empty() ? station_.balancer.can : options_.can));
  }

  signals_.async_wait([this](const boost::system::error_code& ec, int signo) {
    if (!ec) {
      shutdown(signo == SIGTERM ? "SIGTERM" : "SIGINT");
    }
  });

  // The event loop decides enable: SCHED_FIFO before the Modbus driver's thread starts, so
  // that thread (a few short exchanges per poll, the enable write) inherits it too.
  log_line(request_realtime(station_.realtime_priority).text);

  tool_ = std::make_unique<toolctl::ToolController>(tool_params(station_, options_));
  tool_->set_event_handler([this](toolctl::ToolEvent e) {
    // Called on the Modbus driver's thread: hand the event to the loop.
    asio::post(io_, [this, e = std::move(e)] { on_tool_event(e); });
  });

  gx2::Gx2Handlers imu_handlers;
  imu_handlers.on_sample = [this](const ImuSample& s) { on_imu(s); };
  imu_handlers.on_event = [this](const gx2::Gx2Event& e) { on_gx2_event(e); };
  if (recorder_) {
    imu_handlers.on_rx_bytes = [this](TimeNs t, std::span<const std::uint8_t> b) {
      recorder_->imu_bytes(t, false, b);
    };
    imu_handlers.on_tx_bytes = [this](TimeNs t, std::span<const std::uint8_t> b) {
      recorder_->imu_bytes(t, true, b);
    };
  }
  imu_ = std::make_unique<gx2::Gx2Driver>(io_, imu_params(station_, options_), imu_handlers);

  balancer::BalancerHandlers can_handlers;
  can_handlers.on_position = [this](const PositionSample& p) { on_position(p); };
  can_handlers.on_event = [this](const balancer::BalancerEvent& e) { on_balancer_event(e); };
  if (recorder_) {
    auto record = [this](TimeNs t, const protocol::CanFrame& f) { recorder_->can_frame(t, f); };
    can_handlers.on_rx_frame = record;
    can_handlers.on_tx_frame = record;
  }
  balancer_ = std::make_unique<balancer::BalancerNode>(io_, balancer_params(station_, options_),
                                                       can_handlers);

  status_server_ = std::make_unique<StatusServer>(
      io_, options_.status_socket, [this] { return to_json(status()); },
      [this](const std::string& line) { on_operator_command(line); });
  if (station_.hmi) {
    start_hmi();
  }

  // An open cycle in the journal (a crash, a power cut) resumes where it stopped.
  const TimeNs now = host_clock::now();
  if (auto open = journal_.open_cycle()) {
    if (station_.interlock.resume_open_cycle) {
      cycle_id_ = open->cycle.id;
      tracker_->reset(fusion::TrackerInit{}); // restarted mid-cycle: not in the holder (H1)
      const std::vector<int> ok = open->ok_positions();
      const std::vector<int> skipped = open->skipped_positions();
      log_line("resuming cycle " + std::to_string(open->cycle.id) + " with " +
               std::to_string(ok.size()) + " bolt(s) already OK and " +
               std::to_string(skipped.size()) + " skipped");
      for (const auto& e : open->skipped) {
        log_line("still skipped: " + e.message); // the journal's words, with who
      }
      const int due_noks = restore_results(open->cycle.id, open->resume_position());
      handle(interlock_.resume_cycle(now, ok, skipped, due_noks));
      // The interlock waits for the re-anchor (AnchorNeeded above says how); the log says
      // it in the operator's words too.
      log_line(station_.tool.holder
                   ? "operator: put the tool back in its holder to go on with the cycle"
                   : "operator: touch the last bolt done to go on with the cycle");
    } else {
      journal_.end_cycle(open->cycle.id, clock_.to_wall(now), journal::CycleState::Aborted);
      log_line("cycle " + std::to_string(open->cycle.id) + " was open at start-up: aborted");
    }
  }
  if (!cycle_id_ && options_.start_cycle) {
    handle(interlock_.update_command(interlock::OperatorCommand::CycleStart, now));
  }

  if (station_.plant) {
    // Its own thread and SQLite connection: the broker's state never reaches the loop
    // but as log lines.
    plant_ = std::make_unique<plant::Publisher>(
        station_, options_.journal,
        [this](const std::string& line) { asio::post(io_, [this, line] { log_line(line); }); });
    plant_->post_status(plant_status(status()));
    plant_->start();
  }
  tool_->start();
  imu_->start();
  balancer_->start();
  send_command();
  arm_watchdog();
  arm_status();
  log_line("stationd started: station " + station_.name + ", tracker " +
           std::string(tracker_->name()));
}

void StationDaemon::shutdown(const std::string& why) {
  if (stopping_) {
    return;
  }
  stopping_ = true;
  log_line("stopping (" + why + "): tool disabled");
  log_line(to_log_line(latency_.summary()));
  if (tool_) {
    tool_->post(ToolCommand{}); // enable off first, whatever the interlock last wanted
    tool_->stop();              // writes enable off on a live link, joins the thread
  }
  if (imu_) {
    imu_->stop();
  }
  if (balancer_) {
    balancer_->stop();
  }
  if (status_server_) {
    status_server_->stop();
  }
  if (hmi_) {
    hmi_timer_.cancel();
    hmi_->stop();
  }
  if (recorder_) {
    recorder_->flush();
  }
  journal_.flush(); // every queued row written before the process says it stopped
  if (plant_) {
    plant_->stop(); // "offline" retained, acknowledged rows out of the outbox
  }
  log_writer_.flush();
  watchdog_timer_.cancel();
  status_timer_.cancel();
  signals_.cancel();
  io_.stop();
}

void StationDaemon::on_imu(const ImuSample& sample) {
  last_imu_ = sample.arrival;
  ++imu_samples_;
  tracker_->update_imu(sample);
  take_tracker_events();
  deciding_imu_arrival_ = sample.arrival; // an enable decided here is timed from this packet
  handle(interlock_.update_track(tracker_->state(), sample.arrival, links()));
  deciding_imu_arrival_.reset();
  // After the interlock's decision: the teach-in's tracker is off the enable path.
  teach_tracker_->update_imu(sample);
  if (teacher_) {
    teach_sample(sample);
  }
}

void StationDaemon::on_position(const PositionSample& sample) {
  last_position_ = sample.t;
  ++positions_;
  tracker_->update_position(sample);
  teach_tracker_->update_position(sample);
  if (teacher_ && sample.valid) {
    teacher_->balancer(to_eigen(sample.p), sample.t); // each hold's heading (bolt_teacher.hpp)
  }
}

void StationDaemon::on_balancer_event(const balancer::BalancerEvent& event) {
  using K = balancer::BalancerEventKind;
  using S = protocol::Validity::Status;
  if (event.kind == K::Valid) {
    balancer_valid_ = true;
    balancer_lost_ = false;
  } else if (event.kind == K::Invalid || event.kind == K::BusLost) {
    balancer_valid_ = false;
    // A node lost or not operational reaches the interlock at its next update (issue 12:
    // tool off ≤ 300 ms after the last heartbeat); a stale position is left to its own
    // staleness check, which a backlog read after a stall does not trip.
    // (A lost bus stops the positions: that is the staleness check's, too.)
    if (event.kind == K::Invalid) {
      balancer_lost_ =
          event.validity.status == S::HeartbeatLost || event.validity.status == S::NotOperational;
    }
  }
  log_line(std::string("balancer: ") + balancer::to_string(event.kind) +
           (event.detail.empty() ? "" : ": " + event.detail));
  // No interlock update here: staleness is judged by the watchdog's periodic check alone
  // (the balancer's own validity check runs on a timer of its own, and after a stall of
  // the loop it says "stale" just before the waiting frames are read).
}

void StationDaemon::on_gx2_event(const gx2::Gx2Event& event) {
  imu_streaming_ = event.kind == gx2::Gx2EventKind::Streaming;
  log_line(std::string("imu: ") + gx2::to_string(event.kind) +
           (event.detail.empty() ? "" : ": " + event.detail));
  // The watchdog's next periodic check judges the link (no interlock update here).
}

void StationDaemon::on_tool_event(const toolctl::ToolEvent& event) {
  if (stopping_) {
    return;
  }
  // The controller's run state into the tracker (one identification per rundown it
  // ran) and into tool.log when recording.
  tool_reports_.clear();
  tool_feed_.take(event, interlock_.command().bolt, tool_reports_);
  for (const ToolRunReport& r : tool_reports_) {
    if (r.event) {
      tracker_->update_tool(*r.event);
    }
    if (recorder_) {
      recorder_->tool_record(r.record);
    }
  }
  std::visit(
      [this](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, toolctl::ToolLinkUp>) {
          log_line("tool controller: link up on " + e.endpoint);
          journal_tool_link(true, "tool controller: link up on " + e.endpoint + " after " +
                                      std::to_string(e.connect_attempts) + " attempt(s)");
        } else if constexpr (std::is_same_v<T, toolctl::ToolStatus>) {
          handle(interlock_.update_tool_status(to_interlock(e)));
        } else if constexpr (std::is_same_v<T, toolctl::ToolPsetReadback>) {
          handle(interlock_.update_pset_readback(to_interlock(e)));
        } else if constexpr (std::is_same_v<T, toolctl::ToolEnableSent>) {
          on_enable_sent(e);
        } else if constexpr (std::is_same_v<T, toolctl::ToolResult>) {
          // The controller's own id of this tightening, for the journal row the interlock's
          // FasteningResult makes of it (Open Protocol; empty with Modbus).
          last_tightening_ = std::make_pair(e.result_seq, e.tightening_id);
          if (e.caught_up) {
            log_line("tool controller: result " + e.tightening_id +
                     " done while the link was down, fetched after the reconnect");
          }
          handle(interlock_.update_tool_result(to_interlock(e)));
        } else if constexpr (std::is_same_v<T, toolctl::ToolFault>) {
          log_line("tool controller fault: " + e.what);
          if (e.link_lost) {
            journal_tool_link(false,
                              "tool controller: " + e.what + "; the tool counts as disabled");
          }
          if (e.config) {
            handle(interlock_.update_config_error(e.t)); // latched until a reset
          } else {
            handle(interlock_.update_tool_error(e.t, e.error_number, e.good_exchanges));
          }
        }
      },
      event);
  send_command();
}

void StationDaemon::journal_tool_link(bool up, const std::string& text) {
  if (tool_link_journalled_ && *tool_link_journalled_ == up) {
    return; // reconnect attempts that fail again are not a change of the link
  }
  tool_link_journalled_ = up;
  journal_.record_event(journal::EventRecord{cycle_id_, clock_.to_wall(host_clock::now()),
                                             up ? "ToolLinkUp" : "ToolLinkLost", "", "", text});
}

void StationDaemon::on_enable_sent(const toolctl::ToolEnableSent& e) {
  if (!e.enable) {
    return;
  }
  const std::optional<TimeNs> latency = latency_.enable_sent(e.sent_at);
  std::ostringstream text;
  text << "tool: ENABLE sent for " << interlock::bolt_id(station_, e.bolt) << " (pset " << e.pset
       << ", " << std::fixed << std::setprecision(2) << static_cast<double>(e.torque_cnm) / 100.0
       << " N·m)";
  if (latency) {
    text << " " << std::setprecision(3) << static_cast<double>(*latency) / 1e6
         << " ms after the IMU packet";
  }
  log_line(text.str());
}

void StationDaemon::on_operator_command(const std::string& line, const std::string& who) {
  using C = interlock::OperatorCommand;
  const TimeNs now = host_clock::now();
  // "VERB" or "VERB ARGUMENT" (a part id may hold spaces: the rest of the line).
  const auto space = line.find(' ');
  const std::string verb = line.substr(0, space);
  const std::string argument = space == std::string::npos ? "" : line.substr(space + 1);
  command_who_ = who;
  if (verb == "cycle-start") {
    if (!argument.empty()) {
      set_part_id(argument);
    }
    handle(interlock_.update_command(C::CycleStart, now));
  } else if (verb == "part" && !argument.empty()) {
    set_part_id(argument);
  } else if (line == "cycle-stop") {
    handle(interlock_.update_command(C::CycleStop, now));
  } else if (line == "ack") {
    handle(interlock_.update_command(C::AlarmAcknowledge, now));
  } else if (line == "reset") {
    handle(interlock_.update_command(C::FaultReset, now));
  } else if (line == "skip") {
    handle(interlock_.update_command(C::SkipBolt, now));
  } else if (verb.rfind("teach-", 0) == 0) {
    teach_command(verb, argument);
  } else if (line == "supervisor-ack") {
    handle(interlock_.update_command(C::SupervisorAcknowledge, now));
  } else {
    command_who_.clear();
    return; // "status" or empty: nothing to do
  }
  command_who_.clear();
  log_line("operator command: " + line + (who.empty() ? "" : " (by " + who + ")"));
}

void StationDaemon::take_tracker_events() {
  bolt_events_.clear();
  tracker_->take_events(bolt_events_);
  for (const auto& e : bolt_events_) {
    last_identified_ = e;
    std::string text = std::string(e.revision ? "bolt revised: " : "bolt identified: ") +
                       interlock::bolt_id(station_, e.bolt) + " (fastening " +
                       std::to_string(e.fastening_index + 1) + ", candidates";
    for (const auto c : e.candidates) {
      text += " " + interlock::bolt_id(station_, c);
    }
    log_line(text + ")");
    journal_.record_event(journal::EventRecord{cycle_id_, clock_.to_wall(e.t),
                                               e.revision ? "BoltRevised" : "BoltIdentified",
                                               interlock::bolt_id(station_, e.bolt), "", text});
    // A resumed cycle re-anchors at an identified bolt (the operator is asked for the last
    // one done) or in the holder (update_track).
    handle(interlock_.anchor_at_bolt(host_clock::now(), e.bolt));
  }
}

void StationDaemon::handle(std::span<const interlock::Event> events) {
  // The command goes to the driver first: the journal's writes must not delay an enable
  // or, worse, a disable.
  send_command();
  for (const auto& e : events) {
    journal_event(e);
  }
}

void StationDaemon::journal_event(const interlock::Event& e) {
  using K = interlock::EventKind;
  board_.observe(e);
  const std::string text = interlock::describe(e, station_);
  switch (e.kind) {
  case K::CycleStarted:
    if (teacher_) {
      // Teaching: no cycle, the tool stays off (after this update's events are handled).
      asio::post(io_, [this] {
        if (teacher_ && !stopping_) {
          handle(
              interlock_.update_command(interlock::OperatorCommand::CycleStop, host_clock::now()));
        }
      });
    }
    if (e.source != interlock::CycleSource::Resume || !cycle_id_) {
      // A part id given before the cycle (typed, scanned, `cycle-start PART`) is its own.
      part_id_ = std::exchange(next_part_id_, std::string());
      cycle_id_ = journal_.start_cycle(station_.name, station_.sequence, clock_.to_wall(e.t),
                                       part_id_.empty() ? std::optional<std::string>()
                                                        : std::optional<std::string>(part_id_));
      if (tool_ && !part_id_.empty()) {
        tool_->select_part(part_id_); // Open Protocol: MID 0050 before the cycle's first Pset
      }
    }
    break;
  case K::CycleCompleted:
  case K::CycleAborted:
    if (cycle_id_) {
      journal_.end_cycle(*cycle_id_, clock_.to_wall(e.t),
                         e.kind == K::CycleCompleted ? journal::CycleState::Complete
                                                     : journal::CycleState::Aborted);
      cycle_id_.reset();
    }
    part_id_.clear();
    break;
  case K::FasteningResult:
    if (e.result.attributed && cycle_id_) {
      journal::FasteningRecord f = journal::fastening_record(
          e, station_, *cycle_id_, std::string(tracker_->name()) + " tolerance");
      f.time = clock_.to_wall(e.t);
      if (last_tightening_ && last_tightening_->first == e.result.result_seq &&
          !last_tightening_->second.empty()) {
        f.tightening_id = last_tightening_->second;
      }
      // Committed (synchronous FULL) on the writer thread; it counts as recorded then.
      const bool ok = e.result.ok;
      const std::string bolt = f.bolt;
      journal_.record_fastening(f, [this, ok, bolt] {
        asio::post(io_, [this, ok, bolt] {
          if (ok) {
            ++fastenings_ok_;
          }
          log_line("journal: result at " + bolt + " committed");
        });
      });
    }
    break;
  case K::Blocked:
    ++blocked_;
    break;
  default:
    break;
  }
  if (e.kind == K::Blocked || e.kind == K::Reworked || e.kind == K::Alarm || e.kind == K::Fault ||
      e.kind == K::FaultCleared || e.kind == K::AlarmAcknowledged || e.kind == K::FasteningResult ||
      e.kind == K::CycleStarted || e.kind == K::CycleCompleted || e.kind == K::CycleAborted ||
      e.kind == K::BoltSkipped || e.kind == K::AnchorNeeded || e.kind == K::Anchored) {
    journal::EventRecord row = journal::event_record(e, station_, cycle_id_);
    row.time = clock_.to_wall(e.t);
    if (!command_who_.empty()) {
      row.message += " (by " + command_who_ + ")"; // a supervisor's decision: who
    }
    journal_.record_event(row);
  }
  log_line(text);
}

void StationDaemon::send_command() {
  if (stopping_ || !tool_) {
    return;
  }
  const ToolCommand& c = interlock_.command();
  const bool same = posted_once_ && c.enable == posted_.enable && c.bolt == posted_.bolt &&
                    c.sequence_index == posted_.sequence_index && c.pset == posted_.pset &&
                    c.torque_cnm == posted_.torque_cnm;
  if (!same) {
    if (c.enable && !(posted_once_ && posted_.enable)) {
      if (deciding_imu_arrival_) {
        latency_.enable_decided(*deciding_imu_arrival_);
      } else {
        latency_.enable_decided_other();
      }
    } else if (!c.enable && posted_.enable) {
      latency_.disable_decided();
    }
    tool_->post(c); // the driver's mailbox: latest wins, never blocks
    posted_ = c;
    posted_once_ = true;
  }
}

interlock::LinkTimes StationDaemon::links() const {
  interlock::LinkTimes l;
  l.imu = imu_streaming_ ? last_imu_ : interlock::kNever;
  l.balancer = balancer_valid_ ? last_position_ : interlock::kNever;
  l.balancer_lost = balancer_lost_;
  const TimeNs tool = tool_ ? tool_->last_good_exchange() : 0;
  l.tool = (tool_ && tool_->link_up() && tool != 0) ? tool : interlock::kNever;
  l.tool_exchanges = tool_ ? tool_->good_exchanges() : 0;
  return l;
}

void StationDaemon::arm_watchdog() {
  watchdog_timer_.expires_after(session_ms_to_real(options_.watchdog_period_ms));
  watchdog_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) {
      return;
    }
    // Staleness must be seen even when no sample comes at all (the IMU stream stopped).
    handle(interlock_.update_links(host_clock::now(), links()));
    arm_watchdog();
  });
}

void StationDaemon::arm_status() {
  status_timer_.expires_after(session_ms_to_real(options_.status_period_s * 1e3));
  status_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) {
      return;
    }
    const StationStatus now = status();
    log_line(to_log_line(now));
    if (plant_) {
      plant_->post_status(plant_status(now));
    }
    if (recorder_) {
      recorder_->flush();
    }
    arm_status();
  });
}

StationStatus StationDaemon::status() const {
  const TimeNs now = host_clock::now();
  const auto age_ms = [now](TimeNs t) {
    return t == interlock::kNever || t == 0 ? -1.0 : static_cast<double>(now - t) / 1e6;
  };
  const interlock::InterlockStatus is = interlock_.status();
  const TrackState& track = tracker_->state();
  StationStatus s;
  s.station = station_.name;
  s.uptime_s = static_cast<double>(now - started_at_) / 1e9;
  s.cycle_active = is.cycle_active;
  s.cycle_id = cycle_id_.value_or(0);
  s.sequence_index = is.sequence_index;
  s.sequence_length = is.sequence_length;
  s.bolts_done = is.bolts_done;
  s.due_bolt = interlock::bolt_id(station_, is.due_bolt);
  s.bolt_at = interlock::bolt_id(station_, is.bolt_at);
  s.enabled = is.enabled;
  s.disable_reason = interlock::to_string(is.reason);
  s.alarm = interlock::to_string(is.alarm);
  s.faults = is.faults;
  s.fault_text = fault_names(is.faults);
  s.tip = to_eigen(track.tip);
  s.tip_sigma_mm = track.tip_sigma * 1e3;
  s.tracker_valid = track.valid;
  s.tracker = std::string(tracker_->name());
  s.imu_age_ms = age_ms(last_imu_);
  s.balancer_age_ms = age_ms(last_position_);
  s.tool_age_ms = tool_ ? age_ms(tool_->last_good_exchange()) : -1.0;
  s.imu_streaming = imu_streaming_;
  s.balancer_valid = balancer_valid_;
  s.tool_link_up = tool_ && tool_->link_up();
  s.imu_samples = imu_samples_;
  s.imu_checksum_errors = imu_ ? imu_->counters().parser.checksum_errors : 0;
  s.positions = positions_;
  s.fastenings_ok = fastenings_ok_;
  s.blocked = blocked_;
  s.time_scale = host_clock::time_scale();
  s.enable_latency = latency_.summary();
  if (plant_) {
    const plant::PublisherCounters c = plant_->counters();
    s.plant = c.connected ? "connected" : "disconnected";
    s.outbox_depth = c.outbox_depth;
  }
  s.part_id = part_id_;
  return s;
}

void StationDaemon::log_line(const std::string& text) {
  const double t = static_cast<double>(host_clock::now() - started_at_) / 1e9;
  std::ostringstream o;
  o << "[" << std::fixed << std::setprecision(3) << std::setw(9) << t << "] " << text << "\n";
  log_writer_.write(o.str()); // the loop never waits for the file
}

} // namespace fastrack::controller

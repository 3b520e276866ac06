// stationd's wiring (architecture.md): one io_context; IMU and balancer
// samples into the tracker, tracker state into the interlock, the interlock's
// ToolCommand to the Modbus driver, events to the journal and the log. Data
// moves one way; besides the loop there are the Modbus driver's thread, whose
// events are posted back onto the loop, and the journal's writer thread.
#pragma once

#include "enable_latency.hpp"
#include "journal_writer.hpp"
#include "log_writer.hpp"
#include "recording_clock.hpp"
#include "session_recorder.hpp"
#include "station_status.hpp"
#include "status_server.hpp"
#include "tool_run_feed.hpp"

#include <fastrack/balancer/balancer_node.hpp>
#include <fastrack/config/station.hpp>
#include <fastrack/config/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/gx2/gx2_driver.hpp>
#include <fastrack/hmi/cycle_board.hpp>
#include <fastrack/hmi/hmi_server.hpp>
#include <fastrack/interlock/interlock.hpp>
#include <fastrack/journal/journal.hpp>
#include <fastrack/plant/publisher.hpp>
#include <fastrack/teach/bolt_teacher.hpp>
#include <fastrack/teach/taught_station.hpp>
#include <fastrack/toolctl/tool_controller.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace fastrack::controller {

struct DaemonOptions {
  std::string imu_port; ///< serial device (station [imu] port by default)
  std::string can;      ///< CAN endpoint (station [balancer] can by default)
  std::string tool;     ///< tool endpoint: tcp://, rtu: or openprotocol:// ([tool] controller)
  std::filesystem::path journal = "fastrack-journal.db";
  std::optional<std::filesystem::path> record; ///< session folder to write live
  std::string tracker;                         ///< station [tracker] name by default
  int particles = 0;                           ///< 0: station [tracker] particles
  std::filesystem::path status_socket = "/run/fastrack/stationd.sock";
  bool sync_producer = true;        ///< off when SYNC comes from the bus (replay)
  bool start_cycle = false;         ///< start a cycle at once instead of waiting for the holder
  double watchdog_period_ms = 10.0; ///< link-freshness check when no sample arrives
  double status_period_s = 1.0;     ///< status line in the log
  std::filesystem::path hmi_web;    ///< the page's files; empty: hmi::default_web_root()
  double hmi_period_ms = 50.0;      ///< snapshots to the page (real time)
};

class StationDaemon {
public:
  StationDaemon(boost::asio::io_context& io, config::Station station, DaemonOptions options,
                std::ostream& log);
  ~StationDaemon();
  StationDaemon(const StationDaemon&) = delete;
  StationDaemon& operator=(const StationDaemon&) = delete;

  /// Opens the journal (resuming an open cycle), starts the drivers and timers.
  void start();
  /// Tool disabled, journal flushed, drivers stopped; the io_context then runs out.
  void shutdown(const std::string& why);

  StationStatus status() const;
  /// The [hmi] server's bound port (0 without [hmi]).
  std::uint16_t hmi_port() const { return hmi_ ? hmi_->port() : 0; }

private:
  void on_imu(const ImuSample& sample);
  void on_position(const PositionSample& sample);
  void on_balancer_event(const balancer::BalancerEvent& event);
  void on_gx2_event(const gx2::Gx2Event& event);
  void on_tool_event(const toolctl::ToolEvent& event);
  void on_enable_sent(const toolctl::ToolEnableSent& event);
  /// A change of the tool link (up / lost) as a journal event; repeats are not journalled.
  void journal_tool_link(bool up, const std::string& text);
  /// A command from the status socket or the page; `who`: the supervisor, if any.
  void on_operator_command(const std::string& line, const std::string& who = {});
  // The operator's page (station_daemon_hmi.cpp).
  void start_hmi();
  void arm_hmi();
  hmi::Snapshot hmi_snapshot();
  void set_part_id(const std::string& part);
  // Teach-in from the page (a supervisor's commands teach-start, teach-bolt, teach-save,
  // teach-stop): no cycle runs meanwhile, the tool stays disabled.
  void teach_command(const std::string& verb, const std::string& argument);
  void teach_sample(const ImuSample& sample);
  // Resume: the open cycle's results (OK and NOK) from the journal onto the page's board;
  // returns the NOK count at `due_position` for the interlock.
  int restore_results(std::int64_t cycle, int due_position);
  std::string teach_next() const;
  void handle(std::span<const interlock::Event> events);
  void journal_event(const interlock::Event& event);
  void take_tracker_events();
  void send_command();
  interlock::LinkTimes links() const;
  void arm_watchdog();
  void arm_status();
  void log_line(const std::string& text);

  boost::asio::io_context& io_;
  config::Station station_;
  DaemonOptions options_;
  std::ostream& log_;
  LogWriter log_writer_; ///< writes log_ on its own thread
  RecordingClock clock_; ///< journal and log times read as dates
  TimeNs started_at_ = 0;
  bool stopping_ = false;

  std::unique_ptr<fusion::Tracker> tracker_;
  /// The teach-in's own tracker (teach::teach_tracker: no bolts), fed every sample
  /// beside the production one (so it is tracking when a teach-in starts, the tool
  /// anywhere): that one corrects the tip onto the station's bolts as they are in the
  /// file, which would teach a moved bolt where it was and the next ones off by it.
  std::unique_ptr<fusion::Tracker> teach_tracker_;
  interlock::Interlock interlock_;
  JournalWriter journal_; ///< writes on its own thread, in order
  std::optional<SessionRecorder> recorder_;
  std::unique_ptr<gx2::Gx2Driver> imu_;
  std::unique_ptr<balancer::BalancerNode> balancer_;
  std::unique_ptr<toolctl::ToolController> tool_;
  std::unique_ptr<StatusServer> status_server_;
  std::unique_ptr<plant::Publisher> plant_; ///< [plant]: the outbox to the broker, own thread
  std::unique_ptr<hmi::HmiServer> hmi_;
  hmi::CycleBoard board_;
  boost::asio::steady_timer hmi_timer_;
  std::uint64_t hmi_seq_ = 0;
  std::string part_id_;      ///< of the active cycle (Open Protocol MID 0050 sends it on)
  std::string next_part_id_; ///< given before a cycle starts
  std::string command_who_;  ///< the supervisor behind the command being handled
  std::optional<teach::BoltTeacher> teacher_; ///< teach-in from the page, while active
  void start_teaching(const teach::TeachParams& params);
  /// [calibration]: the tracker applies it itself (make_tracker); the teacher's force too.
  fusion::ImuCorrection imu_correction_ = config::to_imu_correction(station_);
  std::vector<std::string> teach_ids_;
  std::vector<teach::NamedBolt> taught_;
  std::string teach_reteach_; ///< the bolt being re-taught, empty: the next of teach_ids_
  std::string teach_message_;
  EnableLatency latency_;
  std::optional<TimeNs> deciding_imu_arrival_; ///< set while an IMU sample's update runs
  boost::asio::steady_timer watchdog_timer_;
  boost::asio::steady_timer status_timer_;
  boost::asio::signal_set signals_;

  // Link health as the interlock sees it.
  TimeNs last_imu_ = interlock::kNever;
  TimeNs last_position_ = interlock::kNever;
  bool balancer_valid_ = false;
  bool balancer_lost_ = false; ///< a node: heartbeat lost or not operational
  bool imu_streaming_ = false;
  std::uint64_t imu_samples_ = 0;
  std::uint64_t positions_ = 0;
  std::uint64_t fastenings_ok_ = 0;
  std::uint64_t blocked_ = 0;

  std::optional<std::int64_t> cycle_id_;
  ToolCommand posted_{};
  bool posted_once_ = false;
  std::vector<fusion::BoltEvent> bolt_events_;
  std::optional<fusion::BoltEvent> last_identified_;
  std::optional<std::pair<std::uint32_t, std::string>> last_tightening_; ///< result_seq, id
  std::optional<bool> tool_link_journalled_;
  ToolRunFeed tool_feed_{station_};         ///< the controller's reports for tracker and tool.log
  std::vector<ToolRunReport> tool_reports_; ///< reused
};

} // namespace fastrack::controller

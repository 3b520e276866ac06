// stationd: the station controller daemon.
//   stationd --station FILE [--imu PATH] [--can EP] [--tool EP] [--journal DB]
//            [--record DIR] [--tracker NAME] [--time-scale X]
// The station file gives every default; SIGTERM/SIGINT disable the tool,
// flush the journal and exit 0.
//
// --time-scale X is for replayed sessions only (must equal `fastrack replay
// --speed X`): the host clock then runs X times the steady clock, so the
// devices' timers, arrival times, Modbus exchanges and every staleness limit
// stay in session time (fastrack/protocol/host_clock.hpp).
#include "station_daemon.hpp"

#include <fastrack/config/station.hpp>
#include <fastrack/core/host_clock.hpp>

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  using namespace fastrack;
  CLI::App app{"stationd — tool-power interlock for one manual fastening station"};
  std::string station_file;
  controller::DaemonOptions options;
  std::string record;
  std::string journal = options.journal.string();
  std::string status_socket = options.status_socket.string();
  bool no_sync = false;
  double time_scale = 1.0;
  app.add_option("--station", station_file, "station file (TOML, wire.md §5)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--imu", options.imu_port, "3DM-GX2 serial port (default: station [imu] port)");
  app.add_option("--can", options.can,
                 "balancer CAN endpoint, socketcan:IFACE or unix:PATH (default: station)");
  app.add_option(
      "--tool", options.tool,
      "tool controller, tcp://HOST:PORT, rtu:DEVICE?baud=… or openprotocol://HOST[:PORT] "
      "(default: station)");
  app.add_option("--journal", journal, "SQLite journal")->capture_default_str();
  app.add_option("--record", record, "write imu.log and can.log live into this session folder");
  app.add_option("--tracker", options.tracker,
                 "imu-mag, kf-fuzzy, kfpf or ekf (default: station [tracker] name)");
  app.add_option("--particles", options.particles, "KF-PF particles (default: station)");
  app.add_option("--status-socket", status_socket, "local socket for `fastrack status`")
      ->capture_default_str();
  std::string hmi_web;
  app.add_option("--hmi-web", hmi_web,
                 "the operator page's files (default: share/fastrack/hmi beside the program)");
  app.add_flag("--no-sync", no_sync,
               "do not produce SYNC: another producer is on the bus (a replay)");
  app.add_flag("--start-cycle", options.start_cycle,
               "start a cycle at once instead of when the tool leaves its holder");
  app.add_option("--time-scale", time_scale,
                 "for replayed sessions only; must equal replay --speed: the host clock runs "
                 "this many times real time (needs --no-sync)")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1000.0));
  CLI11_PARSE(app, argc, argv);
  if (time_scale != 1.0 && !no_sync) {
    // Our SYNC producer runs on the steady clock: its SYNCs would come X times too slowly.
    std::cerr << "stationd: --time-scale " << time_scale
              << " is for replayed sessions: give --no-sync (the replay produces SYNC)\n";
    return 2;
  }

  options.journal = journal;
  options.status_socket = status_socket;
  options.sync_producer = !no_sync;
  options.hmi_web = hmi_web;
  if (!record.empty()) {
    options.record = record;
  }
  try {
    // Before any driver (and the Modbus thread) reads the clock.
    fastrack::host_clock::set_time_scale(time_scale);
    config::Station station = config::load_station(station_file);
    boost::asio::io_context io;
    controller::StationDaemon daemon(io, std::move(station), options, std::cout);
    daemon.start();
    io.run();
  } catch (const std::exception& e) {
    std::cerr << "stationd: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// fastrack calibrate — accelerometer (six- and nine-parameter models) and gyro
// bias from the stationary poses of a session, or guided live from a 3DM-GX2;
// --write puts the result into the station file's [calibration] section.
#include "subcommand.hpp"

#include <fastrack/calibrate/calibration_guide.hpp>
#include <fastrack/calibrate/session_calibration.hpp>
#include <fastrack/config/station.hpp>
#include <fastrack/gx2/gx2_driver.hpp>
#include <fastrack/protocol/gx2.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <csignal>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace fastrack::tools {
namespace {

struct CalibrateArgs {
  std::string session;
  std::string station;
  std::string port;
  bool write = false;
  double noise = 0.05;
  int faces = 6;
};

fusion::CalibrationPoseFinderParams finder_for(const config::Station& st, double noise) {
  fusion::CalibrationPoseFinderParams f;
  f.rate_hz = st.imu.rate_hz;
  f.accel_noise = noise;
  return f;
}

int finish(const calibrate::CalibrationReport& report, const config::Station& station,
           const CalibrateArgs& args) {
  calibrate::write_report(report, std::cout);
  if (!report.six_result.solved) {
    std::cerr << "fastrack calibrate: no calibration: "
              << report.problem.value_or("the model did not converge") << "\n";
    return 1;
  }
  if (args.write) {
    const auto cal = calibrate::to_config(report, station.calibration);
    config::update_calibration_section(station.source, cal);
    std::cout << "wrote [calibration] (" << (report.nine_result.solved ? "nine" : "six")
              << "-parameter model) to " << station.source.string() << "\n";
  }
  return 0;
}

int run_session(const CalibrateArgs& args) {
  const std::filesystem::path station_file =
      args.station.empty() ? std::filesystem::path(args.session) / "station.toml"
                           : std::filesystem::path(args.station);
  const config::Station station = config::load_station(station_file);
  calibrate::SessionCalibrationOptions options;
  options.gravity = station.gravity;
  options.finder = finder_for(station, args.noise);
  options.wire_time_ns = gx2::wire_time_ns(station.imu.packet == "C2" ? 31 : 43, station.imu.baud);
  return finish(calibrate::calibrate_session(args.session, options), station, args);
}

int run_live(const CalibrateArgs& args) {
  if (args.station.empty()) {
    throw std::invalid_argument("--port needs --station (gravity, baud, packet)");
  }
  const config::Station station = config::load_station(args.station);
  calibrate::CalibrationGuideParams gp;
  gp.finder = finder_for(station, args.noise);
  gp.faces = args.faces;
  calibrate::CalibrationGuide guide(gp);
  std::cout << guide.start().text << std::endl;

  boost::asio::io_context io;
  gx2::Gx2DriverParams dp;
  dp.port = args.port;
  dp.baud = station.imu.baud;
  dp.packet = station.imu.packet == "C2" ? gx2::AccelRate : gx2::AccelRateMag;
  gx2::Gx2Handlers handlers;
  std::unique_ptr<gx2::Gx2Driver> driver;
  handlers.on_sample = [&](const ImuSample& s) {
    if (auto m = guide.update(s)) {
      std::cout << m->text << std::endl;
    }
    if (guide.done()) {
      driver->stop();
      io.stop();
    }
  };
  handlers.on_event = [](const gx2::Gx2Event& e) {
    std::cerr << "imu: " << gx2::to_string(e.kind) << (e.detail.empty() ? "" : ": ") << e.detail
              << "\n";
  };
  driver = std::make_unique<gx2::Gx2Driver>(io, dp, handlers);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) {
    driver->stop();
    io.stop();
  });
  driver->start();
  io.run();
  if (!guide.done()) {
    std::cerr << "fastrack calibrate: interrupted after " << guide.captured().size() << " faces\n";
    return 1;
  }
  return finish(calibrate::calibrate_poses(guide.captured(), station.gravity), station, args);
}

const RegisterSubcommand reg{
    "calibrate",
    "accelerometer (six- and nine-parameter) and gyro-bias calibration from stationary poses",
    [](CLI::App& app) -> std::function<int()> {
      auto args = std::make_shared<CalibrateArgs>();
      auto* session =
          app.add_option("--session", args->session, "session folder whose imu.log holds the poses")
              ->check(CLI::ExistingDirectory);
      auto* port = app.add_option("--port", args->port, "live, guided: the 3DM-GX2's serial port");
      session->excludes(port);
      app.add_option("--station", args->station,
                     "station file (default: the session's station.toml)")
          ->check(CLI::ExistingFile);
      app.add_flag("--write", args->write, "write the result into the station's [calibration]");
      app.add_option("--noise", args->noise, "largest per-axis fluctuation of a still pose, m/s²")
          ->capture_default_str()
          ->check(CLI::PositiveNumber);
      app.add_option("--faces", args->faces,
                     "live: faces to capture (9 or more allows the "
                     "nine-parameter model)")
          ->capture_default_str()
          ->check(CLI::Range(6, 64));
      return [args] {
        if (args->session.empty() && args->port.empty()) {
          throw std::invalid_argument("calibrate: give --session DIR or --port DEVICE");
        }
        return args->session.empty() ? run_live(*args) : run_session(*args);
      };
    }};

} // namespace
} // namespace fastrack::tools

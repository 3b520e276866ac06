// fastrack teach — commissioning: teach bolt positions and axes by holding the tool tip
// on each bolt in turn, or the tip offset by pivoting the tool about its tip in a cup.
//   fastrack teach --station FILE --imu PORT --can EP [--bolts B1,B2,…] [--out NEW]
//   fastrack teach --station FILE --session DIR …         (from a recorded session)
//   fastrack teach --station FILE --bolt B3 …             (re-teach B3 only)
//   fastrack teach --station FILE --pivot …               (tip_offset)
// The result is a new station file written by the config writer: [[bolt]] in teach
// order and [sequence] in the same order (a re-teach keeps the rest as it was).
#include "subcommand.hpp"

#include <fastrack/balancer/balancer_node.hpp>
#include <fastrack/balancer/balancer_station.hpp>
#include <fastrack/config/station.hpp>
#include <fastrack/gx2/gx2_driver.hpp>
#include <fastrack/gx2/gx2_station.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/teach/teach_run.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace fastrack::tools {
namespace {

struct TeachArgs {
  std::string station;
  std::string session;
  std::string imu;
  std::string can;
  bool no_sync = false;
  std::string bolts; ///< comma separated
  std::vector<std::string> reteach;
  bool pivot = false;
  std::string out;
  double window_s = 0.8;
  double still_mm = 2.0;
  double timeout_s = 900.0;
  std::string tracker;
  int particles = 0;
  double max_condition = fusion::PivotParams{}.max_condition;
};

std::vector<std::string> split_ids(const std::string& text) {
  std::vector<std::string> ids;
  std::stringstream in(text);
  std::string id;
  while (std::getline(in, id, ',')) {
    if (!id.empty()) {
      ids.push_back(id);
    }
  }
  return ids;
}

std::vector<std::string> ids_to_teach(const TeachArgs& a, const config::Station& station) {
  if (!a.reteach.empty()) {
    return a.reteach;
  }
  if (!a.bolts.empty()) {
    return split_ids(a.bolts);
  }
  if (!station.sequence.empty()) {
    return station.sequence;
  }
  std::vector<std::string> ids;
  for (const auto& b : station.bolts) {
    ids.push_back(b.id);
  }
  if (ids.empty()) {
    throw std::invalid_argument("the station has no bolts: name the ones to teach with --bolts");
  }
  return ids;
}

std::filesystem::path output_file(const TeachArgs& a) {
  if (!a.out.empty()) {
    return a.out;
  }
  std::filesystem::path p(a.station);
  return p.parent_path() / (p.stem().string() + ".taught.toml");
}

void prompt(const teach::TeachRun& run) {
  if (!run.next_id().empty()) {
    std::cout << "put the tip on " << run.next_id() << " and hold still" << std::endl;
  }
}

// Feeds a recorded session as fast as it reads, in arrival order (as `evaluate` does).
void feed_session(teach::TeachRun& run, const config::Station& station, const std::string& dir,
                  const config::Station& reference) {
  const session::SessionFiles files = session::locate(dir);
  session::SessionImuOptions options;
  options.wire_time = gx2::wire_time_ns(station.imu.packet == "C2" ? 31 : 43, station.imu.baud);
  session::SessionImuStream imu(files.imu_log, options);
  session::SessionPositionStream balancer(files.can_log, session::balancer_geometry(station));
  ImuSample sample;
  PositionSample position;
  bool have_position = balancer.next(position);
  prompt(run);
  while (imu.next(sample) && !run.done()) {
    while (have_position && position.t <= sample.t) {
      run.position(position);
      have_position = balancer.next(position);
    }
    if (auto taught = run.imu(sample)) {
      std::cout << teach::describe(*taught, &reference) << std::endl;
      prompt(run);
    }
  }
}

// Live: the drivers on one io_context, until every bolt is taught (or the timeout,
// SIGINT, SIGTERM).
void feed_live(teach::TeachRun& run, const config::Station& station, const TeachArgs& a,
               const config::Station& reference) {
  boost::asio::io_context io;
  gx2::Gx2DriverParams imu_params = gx2::gx2_driver_params(station);
  if (!a.imu.empty()) {
    imu_params.port = a.imu;
  }
  balancer::BalancerNodeParams can_params = balancer::balancer_node_params(station);
  if (!a.can.empty()) {
    can_params.can = a.can;
  }
  can_params.sync_producer = can_params.sync_producer && !a.no_sync;
  std::unique_ptr<gx2::Gx2Driver> imu;
  std::unique_ptr<balancer::BalancerNode> can;
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  boost::asio::steady_timer timeout(io);
  const auto stop = [&] {
    signals.cancel();
    timeout.cancel();
    if (imu) {
      imu->stop();
    }
    if (can) {
      can->stop();
    }
    io.stop();
  };
  gx2::Gx2Handlers ih;
  ih.on_sample = [&](const ImuSample& s) {
    if (auto taught = run.imu(s)) {
      std::cout << teach::describe(*taught, &reference) << std::endl;
      prompt(run);
      if (run.done()) {
        stop();
      }
    }
  };
  ih.on_event = [](const gx2::Gx2Event& e) {
    std::cout << "imu: " << gx2::to_string(e.kind) << (e.detail.empty() ? "" : ": " + e.detail)
              << std::endl;
  };
  balancer::BalancerHandlers bh;
  bh.on_position = [&](const PositionSample& p) { run.position(p); };
  imu = std::make_unique<gx2::Gx2Driver>(io, imu_params, ih);
  can = std::make_unique<balancer::BalancerNode>(io, can_params, bh);
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (!ec) {
      std::cout << "interrupted" << std::endl;
      stop();
    }
  });
  timeout.expires_after(std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1e3)));
  timeout.async_wait([&](const boost::system::error_code& ec) {
    if (!ec) {
      std::cout << "timed out after " << a.timeout_s << " s" << std::endl;
      stop();
    }
  });
  can->start();
  imu->start();
  prompt(run);
  io.run();
}

int run_teach(const TeachArgs& a) {
  const config::Station station = config::load_station(a.station);
  if (a.session.empty() && a.imu.empty() && station.imu.port.empty()) {
    throw std::invalid_argument("give --session DIR or the live devices (--imu, --can)");
  }
  teach::TeachRunParams p;
  p.teach.window_s = a.window_s;
  p.teach.still_radius_m = a.still_mm / 1e3;
  p.tracker = a.tracker;
  p.particles = a.particles;
  p.pivot = a.pivot;
  if (!a.pivot) {
    p.ids = ids_to_teach(a, station);
    for (const auto& id : p.ids) {
      if (!a.reteach.empty() && station.bolt_index(id) < 0) {
        throw std::invalid_argument("--bolt " + id + ": the station has no such bolt");
      }
    }
  }
  teach::TeachRun run(station, p);
  if (a.pivot) {
    std::cout << "pivot: rest the tip in the cup and turn the tool about it (tilt it both ways)"
              << std::endl;
  }
  if (!a.session.empty()) {
    feed_session(run, station, a.session, station);
  } else {
    feed_live(run, station, a, station);
  }

  config::Station out;
  if (a.pivot) {
    fusion::PivotParams pp;
    pp.max_condition = a.max_condition;
    const fusion::PivotRefinement refined = run.pivot(pp);
    const fusion::PivotResult& r = refined.fit;
    std::printf(
        "pivot: %d samples (%d at the ends not in the cup), rotation %.1f°, condition "
        "%.1f, residual rms %.2f mm, max %.2f mm; start orientation corrected by %.2f°, "
        "gyro bias (%.3f, %.3f, %.3f)°/s, gain (%.2f, %.2f, %.2f) %%; the balancer's reading "
        "of the cup drifted %.2f mm\n",
        r.samples, r.trimmed, r.rotation_deg, r.condition, r.rms_residual_m * 1e3,
        r.max_residual_m * 1e3, refined.start_correction_deg,
        refined.gyro_bias.x() * 180.0 / std::numbers::pi,
        refined.gyro_bias.y() * 180.0 / std::numbers::pi,
        refined.gyro_bias.z() * 180.0 / std::numbers::pi, refined.gyro_gain.x() * 100.0,
        refined.gyro_gain.y() * 100.0, refined.gyro_gain.z() * 100.0,
        refined.balancer_drift_m.norm() * 1e3);
    if (r.verdict != fusion::PivotVerdict::Ok) {
      std::cerr << "fastrack teach: pivot refused: " << fusion::to_string(r.verdict);
      if (r.verdict == fusion::PivotVerdict::TooLittleRotation) {
        std::cerr << " (condition " << r.condition << " > " << pp.max_condition
                  << "): turn the tool further, about two axes\n";
      } else if (r.verdict == fusion::PivotVerdict::NotAPivot &&
                 refined.fastest_drift_ms > fusion::PivotRefineParams{}.max_drift_rate_ms) {
        std::cerr << " (the cup's reading moved " << refined.fastest_drift_ms * 1e3
                  << " mm/s, faster than the balancer's error drifts): keep the tip in the cup\n";
      } else if (r.verdict == fusion::PivotVerdict::NotAPivot) {
        std::cerr << " (residual " << r.rms_residual_m * 1e3 << " mm rms > "
                  << pp.max_rms_residual_m * 1e3 << "): keep the tip in the cup\n";
      } else {
        std::cerr << "\n";
      }
      return 1;
    }
    std::printf("tip_offset = [%.4f, %.4f, %.4f] m (was [%.4f, %.4f, %.4f]); pivot at (%.1f, "
                "%.1f, %.1f) mm\n",
                r.tip_offset.x(), r.tip_offset.y(), r.tip_offset.z(), station.tool.tip_offset[0],
                station.tool.tip_offset[1], station.tool.tip_offset[2], r.pivot.x() * 1e3,
                r.pivot.y() * 1e3, r.pivot.z() * 1e3);
    out = station;
    out.tool.tip_offset = {r.tip_offset.x(), r.tip_offset.y(), r.tip_offset.z()};
  } else {
    if (!run.done()) {
      std::cerr << "fastrack teach: " << run.taught().size() << " of " << p.ids.size()
                << " bolts taught (" << run.next_id() << " not): no station file written\n";
      return 1;
    }
    if (!a.reteach.empty()) {
      out = teach::reteach(station, run.taught());
    } else {
      config::Bolt defaults;
      defaults.torque_nm = 10.0; // a new bolt: set torque and Pset before production
      out = teach::taught_station(station, run.taught(), defaults);
    }
  }
  const std::filesystem::path file = output_file(a);
  const std::string text = config::format_station(out);
  config::parse_station(text, file.string()); // what we write must load
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) {
    std::cerr << "fastrack teach: " << file.string() << ": cannot write\n";
    return 1;
  }
  std::cout << "wrote " << file.string() << std::endl;
  return 0;
}

const RegisterSubcommand registration{
    "teach", "Teach bolt positions and axes (tip held still on each) or the tip offset (pivot)",
    [](CLI::App& app) {
      auto a = std::make_shared<TeachArgs>();
      app.add_option("--station", a->station, "station file to start from")
          ->required()
          ->check(CLI::ExistingFile);
      app.add_option("--session", a->session, "teach from a recorded session folder instead")
          ->check(CLI::ExistingDirectory);
      app.add_option("--imu", a->imu, "3DM-GX2 serial port (default: station [imu] port)");
      app.add_option("--can", a->can, "balancer CAN endpoint (default: station)");
      app.add_flag("--no-sync", a->no_sync, "another SYNC producer is on the bus (a replay)");
      app.add_option("--bolts", a->bolts,
                     "ids to teach, in order, comma separated (default: the station's sequence)");
      app.add_option("--bolt", a->reteach, "re-teach only this bolt (repeatable)");
      app.add_flag("--pivot", a->pivot, "calibrate tip_offset by pivoting about the tip");
      app.add_option("--out", a->out, "new station file (default: STATION.taught.toml)");
      app.add_option("--window", a->window_s, "still window recorded per bolt, s (>= 0.5)")
          ->capture_default_str()
          ->check(CLI::Range(0.5, 10.0));
      app.add_option("--still-mm", a->still_mm, "tip within this of the window's mean, mm")
          ->capture_default_str()
          ->check(CLI::Range(0.2, 20.0));
      app.add_option("--timeout", a->timeout_s, "live: give up after this long, s")
          ->capture_default_str();
      app.add_option("--tracker", a->tracker, "tracker (default: the station's)");
      app.add_option("--particles", a->particles, "KF-PF particles (default: the station's)");
      app.add_option("--max-condition", a->max_condition,
                     "pivot: refuse above this condition number")
          ->capture_default_str();
      app.get_option("--bolt")->excludes(app.get_option("--bolts"));
      return [a] { return run_teach(*a); };
    }};

} // namespace
} // namespace fastrack::tools

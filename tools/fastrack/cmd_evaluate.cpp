// fastrack evaluate SESSION... — a tracker over recorded / simulated / reference
// sessions as fast as the CPU allows, scored against truth.csv.
#include "subcommand.hpp"

#include <fastrack/evaluate/evaluation.hpp>
#include <fastrack/evaluate/report.hpp>

#include <iostream>
#include <map>
#include <memory>

namespace fastrack::tools {
namespace {

struct EvaluateArgs {
  std::vector<std::string> sessions;
  std::string tracker = "kfpf";
  int particles = 20;
  std::string init = "station";
  std::uint64_t seed = 1;
  bool json = false;
  std::string trace;
  std::string tool_events = "on";
  std::string magnetometer = "station";
  double start_at_s = 0.0;
  double settle_s = 10.0;
};

int run_evaluate(const EvaluateArgs& args) {
  static const std::map<std::string, evaluate::InitChoice> inits{
      {"station", evaluate::InitChoice::Station},
      {"holder", evaluate::InitChoice::Holder},
      {"truth", evaluate::InitChoice::Truth},
      {"unknown", evaluate::InitChoice::Unknown}};
  evaluate::EvaluationOptions options;
  options.tracker = args.tracker;
  options.particles = args.particles;
  options.init = inits.at(args.init);
  options.seed = args.seed;
  options.tool_events = args.tool_events == "on";
  options.start_at_s = args.start_at_s;
  options.settle_s = args.settle_s;
  if (args.magnetometer != "station") {
    options.use_magnetometer = args.magnetometer == "on";
  }
  for (std::size_t i = 0; i < args.sessions.size(); ++i) {
    if (!args.trace.empty()) {
      // One trace per session: FILE for the first, FILE.N for the others.
      options.trace = args.trace + (i == 0 ? std::string() : "." + std::to_string(i));
    }
    const auto report = evaluate::evaluate_session(args.sessions[i], options);
    if (args.json) {
      evaluate::write_json(report, std::cout);
    } else {
      evaluate::write_text(report, std::cout);
      std::cout << "\n";
    }
  }
  return 0;
}

const RegisterSubcommand reg{
    "evaluate", "run a tracker over session folders and score it against truth.csv",
    [](CLI::App& app) -> std::function<int()> {
      auto args = std::make_shared<EvaluateArgs>();
      app.add_option("sessions", args->sessions, "session folders")
          ->required()
          ->check(CLI::ExistingDirectory);
      app.add_option("--tracker", args->tracker, "kfpf, ekf, imu-mag or kf-fuzzy")
          ->capture_default_str();
      app.add_option("--particles", args->particles, "KF-PF particles")
          ->capture_default_str()
          ->check(CLI::PositiveNumber);
      app.add_option("--init", args->init,
                     "station (holder where the station has one, else unknown), holder, "
                     "truth (first valid truth orientation) or unknown")
          ->capture_default_str()
          ->check(CLI::IsMember({"station", "holder", "truth", "unknown"}));
      app.add_option("--seed", args->seed, "random seed of the particle filter")
          ->capture_default_str();
      app.add_flag("--json", args->json, "one JSON object per session");
      app.add_option("--tool-events", args->tool_events,
                     "on: feed the tool controller's events of the session's tool.log (where "
                     "there is one) to the tracker; off: the IMU alone decides the rundowns")
          ->capture_default_str()
          ->check(CLI::IsMember({"on", "off"}));
      app.add_option("--magnetometer", args->magnetometer,
                     "on / off: the tracker uses the magnetometer (kfpf, imu-mag); station: as "
                     "the station's [tracker] use_magnetometer says")
          ->capture_default_str()
          ->check(CLI::IsMember({"station", "on", "off"}));
      app.add_option("--start-at", args->start_at_s,
                     "a restart in mid-session: the tracker starts this many seconds after the "
                     "first IMU sample, knowing nothing of what came before; the scores start "
                     "there")
          ->capture_default_str()
          ->check(CLI::NonNegativeNumber);
      app.add_option("--settle", args->settle_s,
                     "the \"after the first N s of motion\" figure: N, s")
          ->capture_default_str()
          ->check(CLI::NonNegativeNumber);
      app.add_option("--trace", args->trace,
                     "per-sample CSV t,qw,qx,qy,qz,px,py,pz,tipx,tipy,tipz (FILE.N for the Nth "
                     "further session)");
      return [args] { return run_evaluate(*args); };
    }};

} // namespace
} // namespace fastrack::tools

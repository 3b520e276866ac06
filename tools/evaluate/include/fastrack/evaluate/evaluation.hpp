// One tracker over one session folder (wire.md §4), scored against truth.csv
// when the session has one (architecture.md, "Recording, replay, simulation").
#pragma once

#include <fastrack/evaluate/orientation_score.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::evaluate {

/// `--init`: holder pose, first valid truth orientation, or unknown (tilt from gravity).
/// How the tracker starts. `Station` is what a station does: from the holder pose
/// where the station has a holder, else knowing nothing of the yaw.
enum class InitChoice { Station, Holder, Truth, Unknown };

struct EvaluationOptions {
  std::string tracker = "kfpf";
  int particles = 20;
  InitChoice init = InitChoice::Station;
  std::uint64_t seed = 1;
  /// The magnetometer where the tracker can use it; unset: the station's
  /// [tracker] use_magnetometer.
  std::optional<bool> use_magnetometer;
  std::optional<std::filesystem::path> trace; ///< per-sample CSV, if wanted
  double settle_s = 10.0;                     ///< the "after the first N s of motion" figure
  /// Feed the tool controller's events of tool.log, where the session has one
  /// (`--tool-events off`: the IMU alone decides the rundowns).
  bool tool_events = true;
  /// A restart in mid-session: the tracker starts this many seconds after the
  /// session's first IMU sample and is fed nothing before; the scoring (and its
  /// settle time) starts there too. 0: from the start.
  double start_at_s = 0.0;
};

struct TipAtBolt {
  std::string bolt;
  double t = 0.0; ///< s, session clock
  Eigen::Vector3d error_mm{0, 0, 0};
  double error_total_mm = 0.0;
};

struct AttemptCheck {
  int attempt = 0;
  std::string bolt;
  double t = 0.0;           ///< when the rundown began
  bool tip_at_bolt = false; ///< tracked tip inside the bolt's tolerance just before
  bool unambiguous = false; ///< every hypothesis put the tip at that bolt
  bool track_valid = false; ///< the tracker called its state valid just before
  double error_mm = 0.0;
};

struct EvaluationReport {
  std::filesystem::path session;
  std::string tracker;
  int particles = 0;
  std::string init;
  bool scored = false;        ///< false when the session has no truth.csv
  std::string scored_rule;    ///< which truth rows the orientation figures cover
  long samples = 0;           ///< IMU samples fed
  long positions = 0;         ///< valid balancer positions fed
  double ns_per_sample = 0.0; ///< tracker time per IMU sample (positions included)
  ErrorStats total;
  ErrorStats heading;
  ErrorStats inclination;
  long scored_samples = 0;
  double settle_s = 10.0;        ///< EvaluationOptions::settle_s
  ErrorStats total_after_settle; ///< rows after the first settle_s of motion
  long settled_samples = 0;
  double tip_rmse_mm = 0.0;
  std::vector<TipAtBolt> tip_at_bolts;
  std::vector<std::string> sequence_truth;
  std::vector<std::string> sequence_identified;
  bool sequence_correct = false;
  std::vector<AttemptCheck> attempts;
  long invalid_samples = 0; ///< IMU samples whose state the tracker called not valid
  long tool_events = 0;     ///< tool.log events fed to the tracker (0: none or --tool-events off)
  /// Fastenings the tracker reported beyond the true rundowns (a rundown counted twice,
  /// or a free-run taken for one): max(0, identified − true).
  long extra_fastenings = 0;
  /// Scored rows the tracker called valid with an orientation error above
  /// kWrongDeg: a wrong state passed on as good, which the interlock would trust.
  long valid_wrong_samples = 0;
  static constexpr double kWrongDeg = 10.0;
};

/// Runs and scores; throws SessionError / ConfigError / std::invalid_argument with
/// the place named.
EvaluationReport evaluate_session(const std::filesystem::path& dir,
                                  const EvaluationOptions& options);

} // namespace fastrack::evaluate

// Stationary state with a fuzzy expert system (thesis §5.3.1, Table 5-1,
// Rules 5-1..5-3). Inputs: Ang_vel = ‖ω̂‖ and Acc_fluc = ‖â − mean(â)‖ from the
// KF-filtered signals, Low/Med/High each; rules Low∧Low → Static, Low∧Med →
// Quasi-static, Med∧Low → Quasi-static, otherwise Moving; the centroid is the
// dynamic state in [0, 1]. Stationary when the position sensor's derivative is
// zero AND the dynamic state < 0.5, both for the last 0.1 s (Rule 5-1), and as
// long as both stay so (Rule 5-2). A tool spinning on the balancer wire keeps
// its position but not its angular rate: not stationary.
//
// The membership functions of Fig. 5-4 are not in the thesis text: the
// defaults below are a choice scaled to a 3DM-GX2 (see each field).
#pragma once

#include <fastrack/fusion/detectors/stationary_detector_window.hpp>
#include <fastrack/fusion/fuzzy.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct FuzzyStationaryParams {
  double rate_hz = 100.0;          ///< IMU sample rate, Hz
  double hold_s = 0.1;             ///< both conditions this long, s (Rule 5-1: 0.1 s)
  double dynamic_threshold = 0.5;  ///< dynamic state below this is "not moving"
  double position_rate_hz = 100.0; ///< balancer sample rate, Hz
  /// The position derivative counts as zero while every position of the last hold_s
  /// stays within this of their mean, per axis, m (choice: a few encoder quanta; a
  /// sample-to-sample derivative would be dominated by quantisation).
  double position_still_tolerance = 0.001;
  /// Ang_vel Low is full up to this, rad/s; Med peaks here ×2; High is full from ×4.
  double ang_vel_low = 0.02;
  /// Acc_fluc Low is full up to this, m/s²; Med peaks here ×2; High is full from ×4.
  double acc_fluc_low = 0.05;
  /// A position sample older than this no longer vouches for stillness, s.
  double position_timeout_s = 0.1;
};

struct FuzzyStationaryState {
  bool stationary = false;
  double dynamic_state = 1.0; ///< last centroid, 0 static .. 1 moving
  bool dynamic_low = false;
  TimeNs dynamic_low_since = 0;
  bool position_still = false; ///< the last hold_s of positions is still
  bool have_position = false;
  TimeNs last_position_t = 0;
  Eigen::Vector3d sum{0, 0, 0}; ///< Σ accel since stationary (the growing average)
  std::size_t count = 0;
};

class FuzzyStationaryDetector {
public:
  explicit FuzzyStationaryDetector(const FuzzyStationaryParams& params = {});

  /// KF estimates ω̂ (rad/s) and â (m/s²); `accel_tool` is averaged for the tilt
  /// correction (the tool-frame specific force). Returns stationary().
  bool update_imu(TimeNs t, const Eigen::Vector3d& omega_hat, const Eigen::Vector3d& accel_hat,
                  const Eigen::Vector3d& accel_tool);
  void update_position(TimeNs t, const Eigen::Vector3d& p);

  bool stationary() const { return state_.stationary; }
  double dynamic_state() const { return state_.dynamic_state; }
  /// Average tool-frame specific force over the last 0.1 s, or since stationary began.
  Eigen::Vector3d mean_accel() const;
  /// The dynamic state the rule base gives for these inputs (no state change).
  double infer(double ang_vel, double acc_fluc);
  const FuzzyStationaryParams& params() const { return params_; }
  const FuzzyStationaryState& state() const { return state_; }
  void reset_state();

private:
  FuzzyStationaryParams params_;
  FuzzyStationaryState state_;
  FuzzyEngine engine_;
  SampleWindow<Eigen::Vector3d> accel_hat_;
  SampleWindow<Eigen::Vector3d> accel_tool_;
  SampleWindow<Eigen::Vector3d> position_;
};

} // namespace fastrack::fusion

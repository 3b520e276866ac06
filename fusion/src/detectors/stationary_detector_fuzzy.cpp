// Table 5-1 and Rules 5-1..5-3: fuzzy stationary state.
#include <fastrack/fusion/detectors/stationary_detector_fuzzy.hpp>

#include <cmath>

namespace fastrack::fusion {
namespace {

enum Term : int { kLow = 0, kMed = 1, kHigh = 2 };
enum Out : int { kStatic = 0, kQuasiStatic = 1, kMoving = 2 };

std::size_t samples_in(double seconds_held, double rate_hz) {
  const double n = std::ceil(seconds_held * rate_hz);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

void add_low_med_high(FuzzyEngine& e, std::size_t input, double low) {
  e.add_input_term(input, Membership::left_shoulder(low, 2.0 * low));
  e.add_input_term(input, Membership::triangle(low, 2.0 * low, 4.0 * low));
  e.add_input_term(input, Membership::right_shoulder(2.0 * low, 4.0 * low));
}

FuzzyEngine make_engine(const FuzzyStationaryParams& p) {
  FuzzyEngine e(2, 0.0, 1.0, Conjunction::Min, Implication::Clip);
  add_low_med_high(e, 0, p.ang_vel_low);
  add_low_med_high(e, 1, p.acc_fluc_low);
  // Dynamic state (Fig. 5-4 c): Static centroid 1/6, Quasi-static 1/2, Moving 5/6.
  e.add_output_term(Membership::triangle(0.0, 0.0, 0.5));
  e.add_output_term(Membership::triangle(0.25, 0.5, 0.75));
  e.add_output_term(Membership::triangle(0.5, 1.0, 1.0));
  const int any = FuzzyRule::kAny;
  e.add_rule({{kLow, kLow, any, any}, kStatic, 1.0});      // Table 5-1 rule 1
  e.add_rule({{kLow, kMed, any, any}, kQuasiStatic, 1.0}); // rule 2
  e.add_rule({{kMed, kLow, any, any}, kQuasiStatic, 1.0}); // rule 3
  // Rule 4, "others": every remaining combination.
  e.add_rule({{kHigh, any, any, any}, kMoving, 1.0});
  e.add_rule({{any, kHigh, any, any}, kMoving, 1.0});
  e.add_rule({{kMed, kMed, any, any}, kMoving, 1.0});
  return e;
}

} // namespace

FuzzyStationaryDetector::FuzzyStationaryDetector(const FuzzyStationaryParams& params)
    : params_(params)
    , engine_(make_engine(params))
    , accel_hat_(samples_in(params.hold_s, params.rate_hz))
    , accel_tool_(samples_in(params.hold_s, params.rate_hz))
    , position_(samples_in(params.hold_s, params.position_rate_hz)) {}

void FuzzyStationaryDetector::reset_state() {
  state_ = {};
  accel_hat_.clear();
  accel_tool_.clear();
  position_.clear();
}

double FuzzyStationaryDetector::infer(double ang_vel, double acc_fluc) {
  return engine_.evaluate({ang_vel, acc_fluc, 0.0, 0.0});
}

Eigen::Vector3d FuzzyStationaryDetector::mean_accel() const {
  if (state_.stationary && state_.count > 0) {
    return state_.sum / static_cast<double>(state_.count);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < accel_tool_.size(); ++i) {
    mean += accel_tool_[i];
  }
  return accel_tool_.size() > 0 ? Eigen::Vector3d(mean / static_cast<double>(accel_tool_.size()))
                                : mean;
}

void FuzzyStationaryDetector::update_position(TimeNs t, const Eigen::Vector3d& p) {
  position_.push(p);
  // "The derivative of the position sensor output is zero for the last 0.1 s" (Rule 5-1).
  state_.position_still =
      position_.full() && window_within(position_, params_.position_still_tolerance, nullptr);
  state_.have_position = true;
  state_.last_position_t = t;
}

bool FuzzyStationaryDetector::update_imu(TimeNs t, const Eigen::Vector3d& omega_hat,
                                         const Eigen::Vector3d& accel_hat,
                                         const Eigen::Vector3d& accel_tool) {
  accel_hat_.push(accel_hat);
  accel_tool_.push(accel_tool);
  // Acc_fluc (4-16) against the average of the last 0.1 s.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < accel_hat_.size(); ++i) {
    mean += accel_hat_[i];
  }
  mean /= static_cast<double>(accel_hat_.size());
  const double acc_fluc = (accel_hat - mean).norm();
  state_.dynamic_state = infer(omega_hat.norm(), acc_fluc);

  const bool low = state_.dynamic_state < params_.dynamic_threshold;
  if (!low) {
    state_.dynamic_low = false;
  } else if (!state_.dynamic_low) {
    state_.dynamic_low = true;
    state_.dynamic_low_since = t;
  }
  const bool position_fresh =
      state_.have_position && seconds(t - state_.last_position_t) <= params_.position_timeout_s;
  const bool position_still = state_.position_still && position_fresh;

  const double hold = params_.hold_s - 0.5 / params_.rate_hz;
  const bool now = low && position_still; // the position window already spans hold_s
  if (state_.stationary) {
    // Rule 5-2: stays stationary while both hold now; the average keeps growing.
    if (now) {
      state_.sum += accel_tool;
      ++state_.count;
    } else {
      state_.stationary = false;
      state_.sum.setZero();
      state_.count = 0;
    }
  } else if (now && seconds(t - state_.dynamic_low_since) >= hold) {
    // Rule 5-1: both for the last 0.1 s; the average starts from that 0.1 s.
    state_.stationary = true;
    state_.sum.setZero();
    for (std::size_t i = 0; i < accel_tool_.size(); ++i) {
      state_.sum += accel_tool_[i];
    }
    state_.count = accel_tool_.size();
  }
  return state_.stationary;
}

} // namespace fastrack::fusion

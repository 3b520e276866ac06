#include <fastrack/core/units.hpp>
#include <fastrack/sim/operator_errors.hpp>
#include <fastrack/sim/operator_model.hpp>
#include <fastrack/sim/random_streams.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

namespace fastrack::sim {

namespace {

using config::ConfigError;

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
Eigen::Quaterniond quat(const config::Quat& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

constexpr double kHolderLift = 0.10;    // m, straight up out of the holder
constexpr double kMaxTransitRate = 3.0; // rad/s, peak of a transit's turn (well below 300 °/s)
constexpr double kMaxSpinRate = 4.4;    // rad/s (≈ 250 °/s) when a spin has no duration

class Planner {
public:
  Planner(const config::Station& station, const Scenario& scenario, std::uint64_t seed)
      : station_(station)
      , sc_(scenario)
      , rng_(make_rng(seed, RandomStream::Plan))
      , error_rng_(make_rng(seed, RandomStream::OperatorErrors)) {
    tip_offset_ = vec(station.tool.tip_offset);
    if (station.tool.holder) {
      holder_q_ = quat(station.tool.holder->quaternion);
      holder_p_ = vec(station.tool.holder->tip) - holder_q_ * tip_offset_;
    } else {
      // No holder in the station: a rest pose like wire.md §5's example.
      holder_q_ = Eigen::Quaterniond::Identity();
      holder_p_ = Eigen::Vector3d(0.30, -0.20, 0.15) - tip_offset_;
    }
    sequence_ = station.sequence;
  }

  PlannedSession run() {
    cur_p_ = holder_p_;
    cur_q_ = holder_q_;
    in_holder_ = true;
    if (sc_.op.start == "air") {
      // Hanging on the wire above the holder, turned any way about the vertical.
      cur_p_ += Eigen::Vector3d(0, 0, kHolderLift);
      cur_q_ = Eigen::Quaterniond(Eigen::AngleAxisd(uniform(0.0, 2.0 * std::numbers::pi),
                                                    Eigen::Vector3d::UnitZ())) *
               holder_q_;
      in_holder_ = false;
      begin_cycle(); // no holder to take it from: the session starts the cycle
      hold(sc_.op.holder_start_s, label("stationary"));
    } else {
      hold(sc_.op.holder_start_s, label("holder"));
    }
    for (int c = 0; c < sc_.cycles; ++c) {
      if (c > 0) {
        ScenarioStep rest; // resting in the holder before the next cycle
        rest.action = StepAction::Idle;
        rest.duration = sc_.op.holder_start_s;
        step(rest, 0);
      }
      if (sc_.operator_errors) {
        const std::vector<ScenarioStep> drawn =
            draw_operator_errors(station_, *sc_.operator_errors, error_rng_);
        run_steps(drawn);
      } else {
        run_steps(sc_.steps);
      }
      if (!in_holder_) {
        ScenarioStep back;
        back.action = StepAction::Home;
        back.duration = sc_.op.holder_end_s;
        step(back, 0);
      }
    }
    end_cycle();
    out_.attempts = attempt_;
    return std::move(out_);
  }

private:
  void run_steps(const std::vector<ScenarioStep>& steps) {
    for (std::size_t i = 0; i < steps.size(); ++i) {
      step(steps[i], static_cast<int>(i));
    }
  }

  // The interlock starts a cycle when the tool leaves its holder and ends it when
  // the tool is back: the due bolt follows the same rule here.
  void begin_cycle() {
    end_cycle();
    in_cycle_ = true;
    due_ = 0;
    out_.cycles.emplace_back();
  }
  void end_cycle() {
    if (!in_cycle_) {
      return;
    }
    in_cycle_ = false;
    CycleOutcome& c = out_.cycles.back();
    for (std::size_t i = due_; i < sequence_.size(); ++i) {
      c.open.push_back(sequence_[i]);
    }
  }

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double normal(double sigma) {
    if (sigma <= 0.0) {
      return 0.0;
    }
    return std::normal_distribution<double>(0.0, sigma)(rng_);
  }
  double jitter(double value, double fraction) {
    return value * uniform(1.0 - fraction, 1.0 + fraction);
  }

  static SegmentLabel label(std::string state) {
    SegmentLabel l;
    l.state = std::move(state);
    return l;
  }

  void hold(double duration, SegmentLabel l) {
    out_.trajectory.append(std::make_unique<HoldSegment>(cur_p_, cur_q_, duration), std::move(l));
  }

  void move_to(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double duration,
               double arch = 0.0) {
    out_.trajectory.append(std::make_unique<MoveSegment>(cur_p_, cur_q_, p, q, duration, arch),
                           label("moving"));
    cur_p_ = p;
    cur_q_ = q;
  }

  void take_from_holder() {
    if (!in_holder_) {
      return;
    }
    move_to(cur_p_ + Eigen::Vector3d(0, 0, kHolderLift), cur_q_, jitter(0.8, 0.1) / sc_.op.speed);
    in_holder_ = false;
    begin_cycle();
  }

  /// A natural transit: time grows with distance and with the turn.
  void transit(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    take_from_holder();
    const double dist = (p - cur_p_).norm();
    const double angle = cur_q_.angularDistance(q);
    double t = std::max({0.6 + 1.1 * dist, 1.875 * angle / kMaxTransitRate, 0.8});
    t = jitter(t, 0.1) / sc_.op.speed;
    t = std::max(t, 1.875 * angle / kMaxTransitRate);
    const double arch = dist > 0.15 ? std::min(0.08, 0.25 * dist) : 0.0;
    if (dist < 1e-9 && angle < 1e-9) {
      return;
    }
    move_to(p, q, t, arch);
  }

  const config::Bolt& bolt_of(const ScenarioStep& s, int index) const {
    const int b = station_.bolt_index(s.bolt);
    if (b < 0) {
      throw ConfigError(sc_.source.string(), s.line, key(index, "bolt"),
                        "no bolt \"" + s.bolt + "\" in station " + station_.source.string());
    }
    return station_.bolts[static_cast<std::size_t>(b)];
  }

  static std::string key(int index, const char* k) {
    return "step[" + std::to_string(index) + "]." + k;
  }

  Eigen::Quaterniond visit_orientation(const config::Bolt& b) {
    const double spread = sc_.op.yaw_spread_deg * kRadPerDeg;
    const double yaw = std::clamp(normal(spread), -2.5 * spread, 2.5 * spread);
    return orientation_at_bolt(b, sc_.op.standpoint, yaw);
  }

  void step(const ScenarioStep& s, int index) {
    out_.steps.push_back(s);
    switch (s.action) {
    case StepAction::Fasten:
    case StepAction::Attempt:
      attempt(s, index);
      break;
    case StepAction::Idle:
      hold(s.duration.value_or(5.0), label(in_holder_ ? "holder" : "stationary"));
      break;
    case StepAction::FreeRun:
      freerun(s, index);
      break;
    case StepAction::Shake:
      shake(s);
      break;
    case StepAction::Spin:
      spin(s);
      break;
    case StepAction::Home:
      home(s.duration.value_or(sc_.op.holder_end_s));
      break;
    case StepAction::Pivot:
      pivot(s, index);
      break;
    }
  }

  void attempt(const ScenarioStep& s, int index) {
    const config::Bolt& b = bolt_of(s, index);
    take_from_holder(); // a new cycle if the tool was in its holder: B1 is due again
    const bool due = due_ < sequence_.size() && sequence_[due_] == b.id;
    const std::string due_text =
        due_ < sequence_.size() ? sequence_[due_] + " is due" : "the sequence is complete";
    if (s.action == StepAction::Fasten && !due) {
      throw ConfigError(sc_.source.string(), s.line, key(index, "bolt"),
                        b.id + " is not due (" + due_text +
                            "): the interlock blocks it, so write action = \"attempt\"");
    }
    if (s.action == StepAction::Attempt && due) {
      throw ConfigError(sc_.source.string(), s.line, key(index, "bolt"),
                        b.id +
                            " is the due bolt: the tool would run, so write action = \"fasten\"");
    }
    const Eigen::Vector3d axis = vec(b.axis).normalized();
    const Eigen::Quaterniond q = visit_orientation(b);
    const Eigen::Vector3d p_bolt = vec(b.position) - q * tip_offset_;
    const Eigen::Vector3d p_lift = p_bolt + sc_.op.lift_m * axis;
    transit(p_lift, q);
    move_to(p_bolt, q, jitter(0.8, 0.15) / sc_.op.speed); // a careful approach

    SegmentLabel contact;
    contact.state = "stationary";
    contact.bolt = b.id;
    contact.attempt = ++attempt_;
    contact.expect_enable = due;
    PlannedAttempt planned;
    planned.attempt = attempt_;
    planned.cycle = static_cast<int>(out_.cycles.size());
    planned.bolt = b.id;
    planned.kind = kind_at(b.id);
    planned.expect_enable = due;
    planned.result_ok = due && s.result_ok;
    planned.t_start = out_.trajectory.duration();
    CycleOutcome& cycle = out_.cycles.back();
    if (cycle.first_attempt == 0) {
      cycle.first_attempt = attempt_;
    }
    ++cycle.attempts;
    hold(jitter(sc_.op.settle_s, 0.2), contact);
    if (s.action == StepAction::Fasten) {
      SegmentLabel run = contact;
      run.state = "fastening";
      run.motor = MotorActivity::Rundown;
      const double rundown = s.duration.value_or(uniform(sc_.op.rundown_s[0], sc_.op.rundown_s[1]));
      hold(rundown, run);
      hold(jitter(0.3, 0.2), contact);
      if (s.result_ok) {
        cycle.fastened.push_back(b.id);
        ++due_;
      }
    } else {
      SegmentLabel wait = contact;
      if (s.vibration) {
        wait.motor = MotorActivity::Rundown; // the IMU's vibration only: the tool does not run
      }
      hold(s.duration.value_or(sc_.op.blocked_wait_s), wait);
    }
    planned.t_end = out_.trajectory.duration();
    out_.attempt_list.push_back(std::move(planned));
    move_to(p_lift, q, jitter(0.7, 0.15) / sc_.op.speed);
  }

  /// Pivot calibration (`fastrack teach --pivot`): the tip set in a cup on the bolt, the
  /// tool tilted ±tilt about the fixed x-axis, then the fixed y-axis, through the tip.
  void pivot(const ScenarioStep& s, int index) {
    const config::Bolt& b = bolt_of(s, index);
    take_from_holder();
    const Eigen::Vector3d cup = vec(b.position);
    const Eigen::Quaterniond q = visit_orientation(b);
    const Eigen::Vector3d p_cup = cup - q * tip_offset_;
    const Eigen::Vector3d p_lift = p_cup + sc_.op.lift_m * vec(b.axis).normalized();
    transit(p_lift, q);
    move_to(p_cup, q, jitter(0.8, 0.15) / sc_.op.speed);
    hold(jitter(sc_.op.settle_s, 0.2), label("stationary"));
    const double each = 0.5 * s.duration.value_or(8.0);
    const double tilt = s.tilt_deg * kRadPerDeg;
    const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
    for (const Eigen::Vector3d& axis : axes) {
      out_.trajectory.append(std::make_unique<PivotSegment>(cup, cur_p_, cur_q_, axis, tilt, each),
                             label("moving"));
    }
    hold(jitter(0.5, 0.2), label("stationary"));
    move_to(p_lift, q, jitter(0.7, 0.15) / sc_.op.speed);
  }

  void freerun(const ScenarioStep& s, int index) {
    take_from_holder();
    if (!s.bolt.empty()) {
      const config::Bolt& b = bolt_of(s, index);
      const Eigen::Quaterniond q = visit_orientation(b);
      const Eigen::Vector3d p =
          vec(b.position) + sc_.op.hover_m * vec(b.axis).normalized() - q * tip_offset_;
      transit(p, q);
      hold(jitter(0.3, 0.2), label("stationary"));
    }
    // Free-run is the motor spinning in the air: nothing holds the tool still, so the
    // hand sways it as it goes (a slow wander of a few cm), unlike a rundown, where the
    // socket seated on the bolt holds it against the reaction torque.
    SegmentLabel run = label("freerun");
    run.motor = MotorActivity::FreeRun;
    ShakeShape sway;
    sway.frequency_hz = uniform(0.5, 0.9);
    sway.amplitude = uniform(0.02, 0.04) * Eigen::Vector3d(1.0, 0.8, 0.5);
    for (int i = 0; i < 3; ++i) {
      sway.phase[i] = uniform(0.0, 2.0 * std::numbers::pi);
    }
    sway.wobble_angle = 0.05;
    // The motor starts once the hand is under way (0.5 s into the sway, which fades in over
    // 0.4 s) and stops before it comes to rest again.
    sway.fade_s = 0.4;
    const double lead = 0.5;
    const double running = s.duration.value_or(2.0);
    auto whole = std::make_shared<const ShakeSegment>(cur_p_, cur_q_, sway, running + 2.0 * lead);
    out_.trajectory.append(std::make_unique<SliceSegment>(whole, 0.0, lead), label("moving"));
    out_.trajectory.append(std::make_unique<SliceSegment>(whole, lead, running), run);
    out_.trajectory.append(std::make_unique<SliceSegment>(whole, lead + running, lead),
                           label("moving"));
  }

  void shake(const ScenarioStep& s) {
    take_from_holder();
    ShakeShape shape;
    shape.frequency_hz = s.frequency_hz;
    shape.amplitude = s.amplitude_m * Eigen::Vector3d(1.0, 0.7, 0.5);
    for (int i = 0; i < 3; ++i) {
      shape.phase[i] = uniform(0.0, 2.0 * std::numbers::pi);
    }
    shape.wobble_axis = Eigen::Vector3d(normal(1.0), normal(1.0), normal(1.0));
    if (shape.wobble_axis.norm() < 1e-6) {
      shape.wobble_axis = Eigen::Vector3d::UnitX();
    }
    out_.trajectory.append(
        std::make_unique<ShakeSegment>(cur_p_, cur_q_, shape, s.duration.value_or(3.0)),
        label("shaking"));
  }

  void spin(const ScenarioStep& s) {
    take_from_holder();
    const double angle = 2.0 * std::numbers::pi * s.turns;
    const double duration = s.duration.value_or(1.875 * angle / kMaxSpinRate);
    Eigen::Vector3d wire = vec(station_.balancer.pivot) - cur_p_;
    if (wire.norm() < 1e-6) {
      wire = Eigen::Vector3d::UnitZ();
    }
    const double sign = uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    auto segment =
        std::make_unique<SpinSegment>(cur_p_, cur_q_, wire.normalized(), sign * angle, duration);
    cur_q_ = segment->end().q;
    out_.trajectory.append(std::move(segment), label("moving"));
    hold(0.5, label("stationary"));
  }

  void home(double rest) {
    if (in_holder_) {
      hold(rest, label("holder"));
      return;
    }
    transit(holder_p_ + Eigen::Vector3d(0, 0, kHolderLift), holder_q_);
    move_to(holder_p_, holder_q_, jitter(0.8, 0.1) / sc_.op.speed);
    in_holder_ = true;
    end_cycle();
    hold(rest, label("holder"));
  }

  AttemptKind kind_at(const std::string& bolt) const {
    const auto at = std::find(sequence_.begin(), sequence_.end(), bolt);
    if (at == sequence_.end()) {
      return AttemptKind::Outside;
    }
    const auto position = static_cast<std::size_t>(at - sequence_.begin());
    return position < due_ ? AttemptKind::Done
                           : (position == due_ ? AttemptKind::Due : AttemptKind::Ahead);
  }

  const config::Station& station_;
  const Scenario& sc_;
  std::mt19937_64 rng_;
  std::mt19937_64 error_rng_;
  bool in_cycle_ = false;
  Eigen::Vector3d tip_offset_;
  Eigen::Vector3d holder_p_;
  Eigen::Quaterniond holder_q_;
  Eigen::Vector3d cur_p_;
  Eigen::Quaterniond cur_q_;
  bool in_holder_ = true;
  std::vector<std::string> sequence_;
  std::size_t due_ = 0;
  int attempt_ = 0;
  PlannedSession out_;
};

} // namespace

const char* kind_name(AttemptKind kind) {
  switch (kind) {
  case AttemptKind::Due:
    return "due";
  case AttemptKind::Done:
    return "done";
  case AttemptKind::Ahead:
    return "ahead";
  case AttemptKind::Outside:
    return "outside";
  }
  return "?";
}

Eigen::Quaterniond orientation_at_bolt(const config::Bolt& bolt, const Vec3& standpoint,
                                       double yaw) {
  const Eigen::Vector3d z = vec(bolt.axis).normalized();
  Eigen::Vector3d x = vec(bolt.position) - vec(standpoint);
  x -= x.dot(z) * z;
  if (x.norm() < 1e-6) {
    // Standing on the bolt axis: any direction across it will do.
    x = z.unitOrthogonal();
  }
  x.normalize();
  x = Eigen::AngleAxisd(yaw, z) * x;
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d c;
  c.col(0) = x;
  c.col(1) = y;
  c.col(2) = z;
  return Eigen::Quaterniond(c).normalized();
}

PlannedSession plan_session(const config::Station& station, const Scenario& scenario,
                            std::uint64_t seed) {
  return Planner(station, scenario, seed).run();
}

} // namespace fastrack::sim

// Option 2: IMU + balancer with two KFs and the fuzzy expert system of Ch. 5.
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/tracker_imu_mag_tilt.hpp>
#include <fastrack/fusion/trackers/tracker_kf_fuzzy.hpp>

#include <Eigen/Dense>

#include <cmath>

namespace fastrack::fusion {
namespace {

KfFuzzyParams with_station(KfFuzzyParams p, const StationModel& s) {
  p.stationary.rate_hz = s.imu_rate_hz;
  p.stationary.position_rate_hz = 1.0 / s.position_period_s;
  return p;
}

// Ξ(q): q ⊗ [0, ω] = Ξ(q)·ω, so q̇ = ½ Ξ(q) ω (5-2).
Eigen::Matrix<double, 4, 3> xi(const Eigen::Vector4d& q) {
  Eigen::Matrix<double, 4, 3> m;
  m << -q(1), -q(2), -q(3), q(0), -q(3), q(2), q(3), q(0), -q(1), -q(2), q(1), q(0);
  return m;
}

// Ω(ω): q ⊗ [0, ω] = Ω(ω)·q.
Eigen::Matrix4d omega_matrix(const Eigen::Vector3d& w) {
  Eigen::Matrix4d m;
  m << 0, -w.x(), -w.y(), -w.z(), w.x(), 0, w.z(), -w.y(), w.y(), -w.z(), 0, w.x(), w.z(), w.y(),
      -w.x(), 0;
  return m;
}

} // namespace

KfFuzzyTracker::KfFuzzyTracker(const StationModel& station, const KfFuzzyParams& params)
    : station_(station)
    , params_(with_station(params, station))
    , stationary_(params_.stationary)
    , fastening_(params_.fastening)
    , bolts_(station_, params_.bolt)
    , initial_rest_(InitialRestParams{params_.gyro_bias_s})
    , fastened_(station.bolts.size(), false)
    , holder_(station) {
  events_.reserve(16);
  reset(TrackerInit{});
}

Eigen::Quaterniond KfFuzzyTracker::orientation() const {
  return Eigen::Quaterniond(state_.x_ori(0), state_.x_ori(1), state_.x_ori(2), state_.x_ori(3))
      .normalized();
}

void KfFuzzyTracker::set_orientation(const Eigen::Quaterniond& q_in, double sigma_rad) {
  const Eigen::Quaterniond q = q_in.normalized();
  state_.x_ori.head<4>() << q.w(), q.x(), q.y(), q.z();
  state_.p_ori.topLeftCorner<4, 4>() = Eigen::Matrix4d::Identity() * (0.25 * sigma_rad * sigma_rad);
  state_.p_ori.topRightCorner<4, 3>().setZero();
  state_.p_ori.bottomLeftCorner<3, 4>().setZero();
}

void KfFuzzyTracker::reset(const TrackerInit& init) {
  state_ = {};
  state_.pending_tied.reserve(station_.bolts.size());
  state_.x_ori.setZero();
  state_.x_ori(0) = 1.0;
  state_.p_ori = Eigen::Matrix<double, 7, 7>::Identity() * 0.01;
  state_.x_pos.setZero();
  state_.x_pos(2, 2) = station_.gravity; // A_z at rest
  state_.p_pos = Eigen::Vector3d(0.01, 0.01, 1.0).asDiagonal();
  stationary_.reset_state();
  fastening_.reset_state();
  initial_rest_.reset_state();
  holder_.reset();
  std::fill(fastened_.begin(), fastened_.end(), false);
  events_.clear();
  out_ = {};
  if (init.mode == InitMode::Holder && station_.holder) {
    set_orientation(station_.holder->orientation, 0.01);
    state_.oriented = true;
    state_.x_pos.row(0) =
        (station_.holder->tip - station_.holder->orientation.normalized() * station_.tip_offset)
            .transpose();
    state_.positioned = true;
  } else if (init.mode == InitMode::Known) {
    set_orientation(init.orientation, 0.01);
    state_.oriented = true;
  }
  if (init.position) {
    state_.x_pos.row(0) = init.position->transpose();
    state_.positioned = true;
  }
}

void KfFuzzyTracker::take_events(std::vector<BoltEvent>& out) {
  for (auto& e : events_) {
    out.push_back(std::move(e));
  }
  events_.clear();
}

void KfFuzzyTracker::predict_position(TimeNs t) {
  double dt = seconds(t - state_.t_kf);
  if (!state_.started || dt <= 0.0) {
    return;
  }
  state_.t_kf = t;
  if (dt > params_.max_dt_s) {
    dt = params_.max_dt_s;
  }
  // (5-11) constant acceleration; (5-12) gravity as a deterministic input on Z.
  Eigen::Matrix3d f;
  f << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
  state_.x_pos = f * state_.x_pos;
  state_.x_pos(0, 2) -= 0.5 * station_.gravity * dt * dt;
  state_.x_pos(1, 2) -= station_.gravity * dt;
  // (5-13): process noise on the acceleration, as white noise over dt.
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  q(2, 2) = params_.q_accel * params_.q_accel * dt;
  state_.p_pos = f * state_.p_pos * f.transpose() + q;
}

void KfFuzzyTracker::update_position(const PositionSample& sample) {
  if (!sample.valid) {
    return;
  }
  stationary_.update_position(sample.t, to_eigen(sample.p));
  if (!state_.positioned) {
    state_.x_pos.row(0) = to_eigen(sample.p).transpose();
    state_.x_pos.row(1).setZero();
    state_.positioned = true;
    return;
  }
  predict_position(sample.t);
  // Scalar update on P, the same gain for each axis.
  const double r = params_.position_noise * params_.position_noise;
  const Eigen::Vector3d k = state_.p_pos.col(0) / (state_.p_pos(0, 0) + r);
  const Eigen::RowVector3d innovation = to_eigen(sample.p).transpose() - state_.x_pos.row(0);
  state_.x_pos += k * innovation;
  state_.p_pos -= k * state_.p_pos.row(0);
}

void KfFuzzyTracker::update_imu(const ImuSample& sample) {
  const TimeNs t = sample.t;
  double dt = state_.started ? seconds(t - state_.t_imu) : 0.0;
  if (dt < 0.0 || dt > params_.max_dt_s) {
    dt = 0.0;
  }
  if (!state_.started) {
    state_.started = true;
    state_.t_kf = t;
  }
  state_.t_imu = t;
  const Eigen::Vector3d accel = station_.imu_to_tool * to_eigen(sample.accel);
  Eigen::Vector3d gyro = station_.imu_to_tool * to_eigen(sample.gyro);
  if (params_.gyro_bias_s > 0.0) {
    // Rules 6-1..6-3: ω = 0 during the rest, then the bias removed.
    gyro = initial_rest_.rate_after(t, gyro, accel);
  }
  if (!state_.oriented) {
    set_orientation(tilt_and_yaw(accel, 0.0), 0.5); // Unknown: tilt now, heading 0
    state_.oriented = true;
  }

  // Orientation KF: predict with the state's ω, then measure the gyro (H = [0 I3]).
  {
    const Eigen::Vector4d q = state_.x_ori.head<4>();
    const Eigen::Vector3d w = state_.x_ori.tail<3>();
    Eigen::Matrix<double, 7, 7> f = Eigen::Matrix<double, 7, 7>::Identity();
    f.topLeftCorner<4, 4>() += 0.5 * dt * omega_matrix(w);
    f.topRightCorner<4, 3>() = 0.5 * dt * xi(q);
    const Eigen::Quaterniond qn =
        integrate_body_rate(Eigen::Quaterniond(q(0), q(1), q(2), q(3)), w, dt);
    state_.x_ori.head<4>() << qn.w(), qn.x(), qn.y(), qn.z();
    Eigen::Matrix<double, 7, 7> qn_noise = Eigen::Matrix<double, 7, 7>::Zero();
    qn_noise.bottomRightCorner<3, 3>() =
        Eigen::Matrix3d::Identity() * (params_.b_ang * params_.b_ang * dt); // (5-5)
    state_.p_ori = f * state_.p_ori * f.transpose() + qn_noise;
    const Eigen::Matrix3d s =
        state_.p_ori.bottomRightCorner<3, 3>() +
        Eigen::Matrix3d::Identity() * (params_.gyro_noise * params_.gyro_noise);
    const Eigen::Matrix<double, 7, 3> k = state_.p_ori.rightCols<3>() * s.inverse();
    state_.x_ori += k * (gyro - state_.x_ori.tail<3>());
    state_.p_ori -= k * state_.p_ori.bottomRows<3>();
    state_.x_ori.head<4>().normalize(); // (4-7)
  }
  Eigen::Quaterniond q = orientation();

  // Position KF: predict to now, measure the rotated accelerometer on A. Not
  // during a rundown: the reaction vibration (peaks above 20 m/s², clipped by the
  // accelerometer's range) is no motion of the tool held on the bolt, and fed in it
  // walked the position tens of mm off in the second the rundown lasts, past the
  // bolt gate (5-17). The balancer alone holds the position then.
  const bool fastening = fastening_.update(t, accel);
  const bool vibrating = fastening || accel.norm() > params_.fastening.peak_threshold;
  predict_position(t);
  if (!vibrating) {
    const Eigen::Vector3d a_fixed = q * accel;
    const double r = params_.accel_noise * params_.accel_noise;
    const Eigen::Vector3d k = state_.p_pos.col(2) / (state_.p_pos(2, 2) + r);
    const Eigen::RowVector3d innovation = a_fixed.transpose() - state_.x_pos.row(2);
    state_.x_pos += k * innovation;
    state_.p_pos -= k * state_.p_pos.row(2);
  }

  // Fuzzy stationary state on the filtered ω̂ and Â (Table 5-1).
  const Eigen::Vector3d omega_hat = state_.x_ori.tail<3>();
  const Eigen::Vector3d accel_hat = state_.x_pos.row(2).transpose();
  const bool stationary = stationary_.update_imu(t, omega_hat, accel_hat, accel);
  if (stationary) {
    // Rule 5-3: ω ← 0 and the tilt from the averaged acceleration (4-23..4-26).
    state_.x_ori.tail<3>().setZero();
    set_orientation(correct_tilt(q, stationary_.mean_accel()), 0.01);
    q = orientation();
  } else {
    state_.runtime_s += dt;
  }
  // Tool in its holder (§4.4.2): seated ends a cycle, and the seat is a full correction.
  HolderInputs seat;
  seat.t = t;
  seat.stationary = stationary;
  seat.mean_force = stationary_.mean_accel();
  seat.force = accel;
  seat.rate = gyro;
  seat.have_position = state_.positioned;
  seat.position = state_.x_pos.row(0).transpose();
  seat.orientation = q;
  if (holder_.update(seat)) {
    set_orientation(holder_.pose().orientation, holder_.params().phi_sigma); // (4-30)
    state_.x_ori.tail<3>().setZero();
    state_.runtime_s = 0.0;
    q = orientation();
  }
  if (fastening_.onset()) {
    identify_bolt(t);
  }
  publish(t, stationary, fastening);
}

void KfFuzzyTracker::identify_bolt(TimeNs t) {
  const Eigen::Quaterniond q = orientation();
  const Eigen::Vector3d p = state_.x_pos.row(0).transpose();
  const Eigen::Vector3d tip = p + q * station_.tip_offset; // (5-1)
  BoltDecision d = bolts_.identify(p, tip, state_.runtime_s, fastened_);
  BoltEvent e;
  e.t = t;
  e.fastening_index = state_.fastenings++;
  e.bolt = d.bolt;
  e.candidates = d.candidates;
  e.provisional = d.provisional;
  e.confidence = d.confidence;

  if (d.bolt != kNoBolt && !d.provisional) {
    // Rule 5-11, second part: the next identified fastening settles the provisional one.
    if (state_.pending) {
      const BoltIndex previous =
          bolts_.resolve_previous(state_.pending_tied, d.bolt, tip - state_.pending_tip);
      BoltEvent r;
      r.t = t;
      r.fastening_index = state_.pending_index;
      r.bolt = previous;
      r.candidates = state_.pending_tied;
      r.revision = true;
      r.confidence = 0.5;
      fastened_[static_cast<std::size_t>(state_.pending_bolt)] = false;
      fastened_[static_cast<std::size_t>(previous)] = true;
      events_.push_back(std::move(r));
      state_.pending = false;
    }
    // Rule 5-12 / (5-19): the tool axis is the bolt axis and the tip is on the bolt.
    const BoltModel& b = station_.bolts[static_cast<std::size_t>(d.bolt)];
    set_orientation(orientation_at_bolt(p, b.position, b.axis, station_.tip_offset, q), 0.01);
    state_.x_ori.tail<3>().setZero();
    state_.runtime_s = 0.0;
    fastened_[static_cast<std::size_t>(d.bolt)] = true;
  } else if (d.provisional) {
    state_.pending = true;
    state_.pending_index = e.fastening_index;
    state_.pending_bolt = d.bolt;
    state_.pending_tied.assign(d.tied.begin(), d.tied.end());
    state_.pending_tip = tip;
    fastened_[static_cast<std::size_t>(d.bolt)] = true;
  }
  events_.push_back(std::move(e));
}

void KfFuzzyTracker::publish(TimeNs t, bool stationary, bool fastening) {
  const Eigen::Quaterniond q = orientation();
  out_.t = t;
  set_pose(out_, q, state_.x_pos.row(0).transpose(), station_.tip_offset);
  // 1σ: the position KF's plus the lever of the orientation uncertainty over ‖L‖.
  const double sigma_q = std::sqrt(std::max(0.0, state_.p_ori.topLeftCorner<4, 4>().trace()));
  out_.tip_sigma = std::sqrt(state_.p_pos(0, 0)) + 2.0 * sigma_q * station_.tip_offset.norm();
  out_.stationary = stationary;
  out_.fastening = fastening;
  out_.in_holder = holder_.seated();
  out_.valid = state_.oriented && state_.positioned;
}

std::unique_ptr<Tracker> make_kf_fuzzy_tracker(const StationModel& station, const TrackerOptions&) {
  return std::make_unique<KfFuzzyTracker>(station, KfFuzzyParams{});
}

} // namespace fastrack::fusion

// KF-PF tracker (tracker_kfpf.hpp). Equation numbers are the thesis' (algorithms.md §5).
#include <fastrack/fusion/detectors/holder_start.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/holder_anchor.hpp>
#include <fastrack/fusion/trackers/kfpf/bolt_identification.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_drift.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <utility>

namespace fastrack::fusion {

namespace {
constexpr double kMaxStep = 0.1; ///< s: a longer gap between samples is a dropout, not motion
/// s: IMU motion within this of the last is the same disturbance (a knock rings for
/// 10–20 ms; a hand's slow turn flickers about the stillness limits more often).
constexpr double kKnockGapS = 0.1;
/// rad²: a measurement's variance about an axis it says nothing about.
constexpr double kNoHeadingVariance = 1e6;

/// The rotation's angle about the fixed vertical (of a small-tilt rotation: its
/// effect on the horizontal x axis).
double heading_of(const Eigen::Quaterniond& d) {
  const Eigen::Vector3d x = d * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}
// A motion fit's heading is spread over ±this many of its σ (attitude_from_motion.hpp).
constexpr double kMotionFitSpreadSigmas = 3.0;

AttitudeFromMotionParams with_gravity(AttitudeFromMotionParams p, double gravity) {
  p.gravity = gravity;
  return p;
}

PositionStationaryParams rule_6_4_params(const KfPfParams& params, const StationModel& station) {
  PositionStationaryParams p;
  p.t_stationary = params.still_time_s;
  p.gyro_max_error = params.still_gyro_max;
  p.accel_max_noise = params.still_accel_noise;
  p.position_max_error = params.still_position_error;
  p.position_period_s = station.position_period_s;
  return p;
}
} // namespace

void ParticleArrays::resize(std::size_t n) {
  for (auto* group : {&q}) {
    for (auto& c : *group) {
      c.assign(n, 0.0);
    }
  }
  for (auto* group : {&p, &v, &a, &pc, &vc}) {
    for (auto& c : *group) {
      c.assign(n, 0.0);
    }
  }
  ape.assign(n, 0.0);
  innovation.assign(n, 0.0);
  tape.assign(n, 0.0);
  weight.assign(n, n > 0 ? 1.0 / static_cast<double>(n) : 0.0);
  hypothesis.assign(n, 0);
}

void ParticleArrays::copy_from(const ParticleArrays& s, std::size_t from, std::size_t to) {
  for (std::size_t c = 0; c < 4; ++c) {
    q[c][to] = s.q[c][from];
  }
  for (std::size_t c = 0; c < 3; ++c) {
    p[c][to] = s.p[c][from];
    v[c][to] = s.v[c][from];
    a[c][to] = s.a[c][from];
    pc[c][to] = s.pc[c][from];
    vc[c][to] = s.vc[c][from];
  }
  ape[to] = s.ape[from];
  innovation[to] = s.innovation[from];
  tape[to] = s.tape[from];
  weight[to] = s.weight[from];
  hypothesis[to] = s.hypothesis[from];
}

void ParticleArrays::set_orientation(std::size_t i, const Eigen::Quaterniond& o) {
  q[0][i] = o.w();
  q[1][i] = o.x();
  q[2][i] = o.y();
  q[3][i] = o.z();
}

void ParticleArrays::place(std::size_t i, const Eigen::Quaterniond& o, double w) {
  set_orientation(i, o);
  weight[i] = w;
  ape[i] = 0.0;
  innovation[i] = 0.0;
}

void ParticleArrays::restart_calculated_tracks() {
  for (std::size_t c = 0; c < 3; ++c) {
    std::copy(p[c].begin(), p[c].end(), pc[c].begin());
    std::copy(v[c].begin(), v[c].end(), vc[c].begin());
  }
}

Eigen::Quaterniond ParticleArrays::mean_orientation(std::size_t centre) const {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < size(); ++i) {
    const double dot = q[0][i] * q[0][centre] + q[1][i] * q[1][centre] + q[2][i] * q[2][centre] +
                       q[3][i] * q[3][centre];
    const double w = (dot < 0.0 ? -1.0 : 1.0) * weight[i];
    sum += w * Eigen::Vector4d(q[0][i], q[1][i], q[2][i], q[3][i]);
  }
  return Eigen::Quaterniond(sum[0], sum[1], sum[2], sum[3]).normalized();
}

KfPf::KfPf(const StationModel& station, const KfPfParams& params, std::uint64_t seed)
    : station_(station)
    , params_(params)
    , refiner_(params.refiner)
    , heading_check_(params.heading_check)
    , attitude_(with_gravity(params.attitude_from_motion, station.gravity))
    , magnetic_(params.magnetometer) {
  if (params_.particles < 1) {
    throw std::invalid_argument("kfpf: particles must be at least 1");
  }
  if (params_.window_s <= 0.0 || params_.first_window_unknown_s <= 0.0) {
    throw std::invalid_argument("kfpf: window lengths must be positive");
  }
  st_.seed = seed;
  reset(TrackerInit{});
}

Eigen::Quaterniond KfPf::particle(std::size_t i) const {
  return st_.particles.orientation(i);
}

void KfPf::reset(const TrackerInit& init) {
  TrackerInit resolved = init;
  if (resolved.mode == InitMode::Holder) {
    if (!station_.holder) {
      throw std::invalid_argument("kfpf: --init holder needs a [tool] holder in the station");
    }
    resolved.orientation = station_.holder->orientation;
    resolved.position = station_.holder->tip - station_.holder->orientation * station_.tip_offset;
  }
  const auto n = static_cast<std::size_t>(params_.particles);
  const std::uint64_t seed = st_.seed;
  st_ = KfPfState();
  st_.seed = seed;
  st_.init = resolved;
  st_.holder = HolderWatch(station_);
  st_.rundown = RundownArbiter(params_.rundown); // rundown hook (rundown_arbiter.hpp)
  st_.initial_rest =
      InitialRestEstimator(InitialRestParams{params_.bias_time_s, params_.bias_over_initial_rest});
  st_.rest = PositionStationaryDetector(rule_6_4_params(params_, station_));
  if (resolved.mode != InitMode::Known) {
    attitude_.reserve(st_.attitude, station_.imu_rate_hz);
  }
  st_.particles.resize(n);
  st_.scratch.resize(n);
  st_.noise.assign(3 * n, 0.0);
  st_.riccati.set_params(params_.position);
  st_.balancer_drift.reset(params_.balancer_drift, station_.position_max_error / std::sqrt(3.0),
                           station_.position_max_error);
  st_.random.seed_with(st_.seed);
  st_.hypotheses.assign(1, SequenceHypothesis{});
  st_.hypotheses.reserve(n + 1);
  st_.identified.reserve(station_.bolts.size() + 64);
  st_.events.reserve(16);
  st_.out.orientation = to_quat(st_.init.orientation);
  st_.out.hypotheses.reserve(n + 1);
}

double KfPf::noise_scale() const {
  if (params_.unknown_noise_settle_s <= 0.0) {
    return 1.0;
  }
  // Thesis §6.4.1: high initial noise decreasing monotonically to its final value;
  // the same schedule again from a re-spread after gyro saturation.
  double since = std::numeric_limits<double>::infinity();
  if (st_.init.mode == InitMode::Unknown) {
    since = st_.moving_time_s;
  }
  if (st_.reacquiring) {
    since = std::min(since, st_.moving_time_s - st_.reacquire_start_s);
  }
  const double left = std::max(0.0, 1.0 - since / params_.unknown_noise_settle_s);
  return 1.0 + (params_.unknown_noise_gain - 1.0) * left;
}

bool KfPf::track_saturation(const Eigen::Vector3d& raw_gyro) {
  // A component at the range is clipped (thesis Table 6-4: beyond the linear range
  // the integrated angle falls short by an unknown amount). A clipped A/D output
  // sits on its limit: the same reading twice running. A fast rate that is not
  // clipped (a sensor with a wider range than the station says, e.g. BROAD's) moves
  // from sample to sample and is not taken for saturation.
  const double limit = params_.saturation_fraction * station_.gyro_range;
  bool clipped = false;
  for (Eigen::Index a = 0; a < 3; ++a) {
    const bool flat = std::abs(raw_gyro[a] - st_.previous_raw_gyro[a]) <=
                      params_.saturation_flat_fraction * std::abs(raw_gyro[a]);
    if (std::abs(raw_gyro[a]) >= limit && flat) {
      clipped = true;
      const double sign = raw_gyro[a] < 0.0 ? -1.0 : 1.0;
      st_.saturation_axis += sign * (station_.imu_to_tool * Eigen::Vector3d::Unit(a));
    }
  }
  st_.previous_raw_gyro = raw_gyro;
  if (clipped) {
    ++st_.saturated_samples;
  }
  return clipped;
}

void KfPf::respread_after_saturation() {
  HeadingConsistency::clear(st_.heading_check); // its sums were of the heading lost
  // The angle about the clipped axis fell short by an unknown amount, with the
  // sign of the clipped rate, at most (true rate − range)·T_clip: spread the
  // particles over [0, that bound] about the axis (360°/N apart, as (6-19), when
  // the bound is a full turn) and let the windows choose again.
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const double norm = st_.saturation_axis.norm();
  const Eigen::Vector3d axis =
      norm > 0.0 ? Eigen::Vector3d(st_.saturation_axis / norm) : Eigen::Vector3d::UnitZ();
  const double bound = params_.saturation_rate_margin * station_.gyro_range * st_.saturated_time_s;
  const double full = 2.0 * std::numbers::pi;
  const double span = std::min(bound, full);
  const double offset = st_.random.uniform();
  for (std::size_t i = 0; i < n; ++i) {
    const double angle = span * (static_cast<double>(i) + offset) / static_cast<double>(n);
    const Eigen::Quaterniond q =
        (particle(i) * rotation_vector_to_quaternion(angle * axis)).normalized();
    ps.place(i, q, 1.0 / static_cast<double>(n));
  }
  ps.restart_calculated_tracks();
  st_.saturation_axis.setZero();
  st_.saturated_time_s = 0.0;
  st_.window_elapsed_s = 0.0;
  if (bound <= params_.saturation_valid_max_rad) {
    // A short clip: the spread covers it, the next window chooses, the track stays valid.
    st_.orientation_known = true;
    return;
  }
  st_.window_length_s = params_.first_window_unknown_s;
  st_.orientation_known = false;
  st_.refiner.engaged = false; // the cloud acquires again
  st_.reacquiring = true;
  st_.heading_anchored = false;
  st_.reacquire_start_s = st_.moving_time_s;
}

void KfPf::draw_particles(const Eigen::Quaterniond& centre, double sigma, bool spread_yaw,
                          const Eigen::Vector3d& mean_force) {
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const double offset = spread_yaw ? 2.0 * std::numbers::pi * st_.random.uniform() : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Quaterniond q = centre;
    if (spread_yaw) {
      // (6-19) yaw 360°/N apart about the tilt from the first rest.
      const double yaw =
          offset + 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
      q = tilt_and_yaw(mean_force, yaw);
    } else if (sigma > 0.0) {
      const Eigen::Vector3d r(st_.random.normal(), st_.random.normal(), st_.random.normal());
      q = (centre * rotation_vector_to_quaternion(sigma * r)).normalized();
    }
    ps.set_orientation(i, q);
  }
}

bool KfPf::found_rest() const {
  if (station_.imu_rate_hz <= 0.0) {
    return true;
  }
  const double rested_s =
      static_cast<double>(st_.initial_rest.state().samples) / station_.imu_rate_hz;
  return rested_s >= 0.5 * params_.bias_time_s;
}

bool KfPf::start_without_rest() const {
  return st_.init.mode == InitMode::Unknown && !found_rest();
}

bool KfPf::started_in_holder() const {
  std::optional<Eigen::Vector3d> point;
  if (st_.have_position) {
    point = corrected_reading(st_);
  }
  return found_rest() && rest_was_in_holder(station_, st_.initial_rest.mean_force(), point);
}

bool KfPf::draw_about_motion_fit(const AttitudeFromMotionResult& fit) {
  // The fit's heading to ±3σ, the particles evenly over it (the full circle, as
  // (6-19), when the motion showed little of it); its tilt with its spread, at
  // least what a converged cloud misses.
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const double heading_sigma = std::sqrt(std::max(fit.attitude_cov(2, 2), 0.0));
  const double half_span = std::min(std::numbers::pi, kMotionFitSpreadSigmas * heading_sigma);
  // The tilt given the heading (the Schur complement): the headings are laid out on
  // a grid, so each particle's tilt is the one that goes with its heading.
  const Eigen::Matrix3d& c = fit.attitude_cov;
  Eigen::Matrix2d tilt_cov = c.topLeftCorner<2, 2>();
  if (c(2, 2) > 0.0) {
    tilt_cov -= c.topRightCorner<2, 1>() * c.bottomLeftCorner<1, 2>() / c(2, 2);
  }
  const double floor = params_.orientation_sigma_floor;
  tilt_cov.diagonal().array() += floor * floor;
  const Eigen::Matrix2d tilt_root = tilt_cov.llt().matrixL();
  const double offset = st_.random.uniform();
  for (std::size_t i = 0; i < n; ++i) {
    const double yaw =
        half_span * (2.0 * (static_cast<double>(i) + offset) / static_cast<double>(n) - 1.0);
    const Eigen::Vector2d tilt =
        tilt_root * Eigen::Vector2d(st_.random.normal(), st_.random.normal());
    const Eigen::Quaterniond q =
        (rotation_vector_to_quaternion(Eigen::Vector3d(tilt.x(), tilt.y(), yaw)) * fit.orientation)
            .normalized();
    ps.set_orientation(i, q);
  }
  return half_span >= std::numbers::pi;
}

void KfPf::finish_initialisation(const Eigen::Vector3d& mean_force, const Eigen::Vector3d& bias,
                                 const AttitudeFromMotionResult* fit) {
  st_.gyro_bias = bias;
  const bool unknown = st_.init.mode == InitMode::Unknown;
  auto& ps = st_.particles;
  // A fit that saw the heading drew the cloud about it: one ordinary window
  // chooses among headings that close.
  bool choosing_from_circle = unknown;
  if (fit) {
    choosing_from_circle = draw_about_motion_fit(*fit);
  } else {
    draw_particles(st_.init.orientation, unknown ? 0.0 : params_.known_init_sigma, unknown,
                   mean_force);
    // The rest ended with a disturbance that was the motion's start: its turn.
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const Eigen::Quaterniond q = (particle(i) * st_.disturbance_turn).normalized();
      ps.set_orientation(i, q);
    }
  }
  Eigen::Vector3d p0 = st_.init.position.value_or(Eigen::Vector3d::Zero());
  if (st_.have_position) {
    p0 = corrected_reading(st_); // the first rest may have been in the holder
  }
  for (std::size_t c = 0; c < 3; ++c) {
    std::fill(ps.p[c].begin(), ps.p[c].end(), p0[static_cast<Eigen::Index>(c)]);
    std::fill(ps.pc[c].begin(), ps.pc[c].end(), p0[static_cast<Eigen::Index>(c)]);
    std::fill(ps.v[c].begin(), ps.v[c].end(), 0.0);
    std::fill(ps.vc[c].begin(), ps.vc[c].end(), 0.0);
    std::fill(ps.a[c].begin(), ps.a[c].end(), 0.0);
  }
  st_.riccati.reset();
  st_.t_kf = st_.t_imu;
  st_.window_elapsed_s = 0.0;
  st_.window_length_s = choosing_from_circle ? params_.first_window_unknown_s : params_.window_s;
  st_.orientation_known = !unknown;
  st_.heading_anchored = !unknown;
  st_.best = 0;
  st_.phase = KfPfPhase::Tracking;
  if (!unknown && params_.refiner.enabled) {
    const double s = params_.known_init_sigma;
    refiner_.seed(st_.refiner, st_.init.orientation * st_.disturbance_turn,
                  s * s * Eigen::Matrix3d::Identity(), p0, Eigen::Vector3d::Zero(), st_.gyro_bias,
                  false);
  }
}

void KfPf::track_heading_observation(double dt) {
  const bool moving = !st_.stationary && !st_.on_bolt;
  if (st_.translating) {
    st_.reobserved_s += dt;
    if (st_.reobserved_s >= params_.window_s) {
      heading_observed();
    }
  } else if (moving && st_.imu_moving) {
    st_.unobserved_s += dt;
    st_.reobserved_s = 0.0;
    if (params_.heading_unobserved_s > 0.0 && st_.unobserved_s >= params_.heading_unobserved_s) {
      st_.heading_unobserved = true;
    }
  }
}

void KfPf::heading_observed() {
  st_.unobserved_s = 0.0;
  st_.reobserved_s = 0.0;
  st_.heading_unobserved = false;
}

double KfPf::correct_heading(double correction, double sigma, double cloud_gain) {
  double applied = 0.0;
  if (st_.refiner.engaged) {
    // A measurement of the heading only: the tilt's variance is "unknown".
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(correction, Eigen::Vector3d::UnitZ()));
    const Eigen::Matrix3d r =
        Eigen::Vector3d(kNoHeadingVariance, kNoHeadingVariance, sigma * sigma).asDiagonal();
    const Eigen::Quaterniond before = st_.refiner.q;
    refiner_.update_attitude(st_.refiner, turn * st_.refiner.q, r);
    applied = heading_of(st_.refiner.q * before.conjugate());
  }
  // The cloud: the correction measured against the refiner's heading, taken to the
  // cloud's mean, a share of it (a complementary pull: in rotation without
  // translation the windows carry nothing of the heading).
  double cloud_correction = correction;
  if (st_.refiner.engaged) {
    cloud_correction +=
        heading_of(st_.refiner.q * st_.particles.mean_orientation(st_.best).conjugate()) - applied;
  }
  rotate_cloud(cloud_gain * cloud_correction);
  return st_.refiner.engaged ? applied : cloud_gain * correction;
}

void KfPf::rotate_cloud(double angle) {
  const double half = 0.5 * std::remainder(angle, 2.0 * std::numbers::pi);
  const double c = std::cos(half);
  const double sn = std::sin(half);
  auto& q = st_.particles.q;
  for (std::size_t i = 0; i < st_.particles.size(); ++i) {
    // Rz ⊗ q_i, Rz = (cos, 0, 0, sin) of the half angle.
    const double w = q[0][i];
    const double x = q[1][i];
    const double y = q[2][i];
    const double z = q[3][i];
    q[0][i] = c * w - sn * z;
    q[1][i] = c * x - sn * y;
    q[2][i] = c * y + sn * x;
    q[3][i] = c * z + sn * w;
  }
}

void KfPf::measure_cloud() {
  const auto& ps = st_.particles;
  const std::size_t n = ps.size();
  st_.cloud_mean = ps.mean_orientation(st_.best);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Quaterniond d = particle(i) * st_.cloud_mean.conjugate();
    if (d.w() < 0.0) {
      d.coeffs() = -d.coeffs();
    }
    // Small angles: the rotation vector is twice the vector part.
    const Eigen::Vector3d r = 2.0 * d.vec();
    cov += ps.weight[i] * r * r.transpose();
    total += ps.weight[i];
  }
  st_.cloud_cov = total > 0.0 ? Eigen::Matrix3d(cov / total) : cov;
}

void KfPf::seed_refiner_from_cloud(bool keep_biases) {
  if (!params_.refiner.enabled) {
    return;
  }
  measure_cloud();
  const auto& ps = st_.particles;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    p += ps.weight[i] * Eigen::Vector3d(ps.p[0][i], ps.p[1][i], ps.p[2][i]);
    v += ps.weight[i] * Eigen::Vector3d(ps.v[0][i], ps.v[1][i], ps.v[2][i]);
  }
  // The cloud's spread, at least what a converged cloud misses (the bolt gain's floors).
  const double tilt = params_.orientation_sigma_floor;
  const double heading = params_.heading_sigma_floor;
  Eigen::Matrix3d cov = st_.cloud_cov;
  cov.diagonal() += Eigen::Vector3d(tilt * tilt, tilt * tilt, heading * heading);
  if (!st_.heading_anchored) {
    // Chosen by windows alone (an unknown start, a re-spread): the heading is known
    // only to the grain of the first window's particles, 360°/N apart.
    const double grain = std::numbers::pi / static_cast<double>(ps.size());
    cov(2, 2) += grain * grain;
  }
  const bool biases_kept = keep_biases && st_.refiner.engaged;
  refiner_.seed(st_.refiner, st_.cloud_mean, cov, p, v, st_.gyro_bias, keep_biases);
  if (st_.bias_from_motion && !biases_kept) {
    refiner_.widen_gyro_bias(st_.refiner, st_.gyro_bias_sigma);
  }
}

void KfPf::check_refiner() {
  if (!params_.refiner.enabled || !st_.orientation_known) {
    return;
  }
  measure_cloud();
  if (!st_.refiner.engaged) {
    seed_refiner_from_cloud(false);
    return;
  }
  const double gate = params_.refiner.fallback_sigmas;
  if (refiner_.distance2(st_.refiner, st_.cloud_mean, st_.cloud_cov) > gate * gate) {
    seed_refiner_from_cloud(true);
    ++st_.refiner.fallbacks;
    return;
  }
  const double tilt = params_.refiner.cloud_tilt_sigma;
  if (tilt > 0.0) {
    // The cloud's tilt, not its heading (RefinerParams::cloud_tilt_sigma): about the
    // fixed vertical the measurement carries nothing.
    Eigen::Matrix3d r = st_.cloud_cov + tilt * tilt * Eigen::Matrix3d::Identity();
    r(2, 2) += kNoHeadingVariance;
    refiner_.update_attitude(st_.refiner, st_.cloud_mean, r);
  }
  if (st_.bias_from_motion) {
    // No rest gave the bias: the refiner's, which every position update improves,
    // is the particles' best too.
    st_.gyro_bias = st_.refiner.gyro_bias;
  }
}

void KfPf::predict_means(double dt) {
  if (dt <= 0.0) {
    return;
  }
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const double h = 0.5 * dt * dt;
  for (std::size_t c = 0; c < 3; ++c) {
    double* p = ps.p[c].data();
    double* v = ps.v[c].data();
    const double* a = ps.a[c].data();
    for (std::size_t i = 0; i < n; ++i) {
      p[i] += v[i] * dt + a[i] * h;
      v[i] += a[i] * dt;
    }
  }
}

void KfPf::step_particles(const Eigen::Vector3d& omega, const Eigen::Vector3d& force, double dt,
                          TimeNs t) {
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const bool still = st_.stationary || st_.on_bolt;
  // The shared Riccati step: one covariance and gain for every particle and axis.
  // On a bolt the accelerometer measures the rundown's vibration, not the tool's
  // motion: the balancer alone holds the position then.
  const double kf_dt = std::clamp(seconds(t - st_.t_kf), 0.0, kMaxStep);
  st_.riccati.predict(kf_dt);
  // Nor does it after a knock on the case (KfPfParams::impulse_jerk).
  const bool no_accel = st_.on_bolt || st_.knocked;
  const PositionGain k = no_accel ? PositionGain::Zero() : st_.riccati.update_acceleration();
  st_.t_kf = std::max(st_.t_kf, t);

  if (!still) {
    apply_process_noise(dt);
  }

  double* qw = ps.q[0].data();
  double* qx = ps.q[1].data();
  double* qy = ps.q[2].data();
  double* qz = ps.q[3].data();
  double* px = ps.p[0].data();
  double* py = ps.p[1].data();
  double* pz = ps.p[2].data();
  double* vx = ps.v[0].data();
  double* vy = ps.v[1].data();
  double* vz = ps.v[2].data();
  double* ax = ps.a[0].data();
  double* ay = ps.a[1].data();
  double* az = ps.a[2].data();
  double* cpx = ps.pc[0].data();
  double* cpy = ps.pc[1].data();
  double* cpz = ps.pc[2].data();
  double* cvx = ps.vc[0].data();
  double* cvy = ps.vc[1].data();
  double* cvz = ps.vc[2].data();
  double* ape = ps.ape.data();
  // q ⊗ exp(½ω dt) is the same quaternion for every particle (the noise is applied
  // apart): series to fourth order in the half angle.
  const double rx = omega.x() * 0.5 * dt;
  const double ry = omega.y() * 0.5 * dt;
  const double rz = omega.z() * 0.5 * dt;
  const double r2 = rx * rx + ry * ry + rz * rz;
  const double cw = 1.0 - r2 * (0.5 - r2 / 24.0);
  const double sv = 1.0 - r2 * (1.0 / 6.0 - r2 / 120.0);
  const double dx = rx * sv;
  const double dy = ry * sv;
  const double dz = rz * sv;
  const double kh = 0.5 * kf_dt * kf_dt;
  const double ch = 0.5 * dt * dt;
  const double k0 = k[0];
  const double k1 = k[1];
  const double k2 = k[2];
  const double fx = force.x();
  const double fy = force.y();
  const double fz = force.z();
  const double g = station_.gravity;
  for (std::size_t i = 0; i < n; ++i) {
    // q ⊗ dq, then normalised.
    double w = qw[i] * cw - qx[i] * dx - qy[i] * dy - qz[i] * dz;
    double x = qw[i] * dx + qx[i] * cw + qy[i] * dz - qz[i] * dy;
    double y = qw[i] * dy - qx[i] * dz + qy[i] * cw + qz[i] * dx;
    double z = qw[i] * dz + qx[i] * dy - qy[i] * dx + qz[i] * cw;
    const double inv = 1.0 / std::sqrt(w * w + x * x + y * y + z * z);
    w *= inv;
    x *= inv;
    y *= inv;
    z *= inv;
    qw[i] = w;
    qx[i] = x;
    qy[i] = y;
    qz[i] = z;
    // C^i·a − g (6-4): v' = v + 2w(u×v) + 2u×(u×v).
    const double tx = 2.0 * (y * fz - z * fy);
    const double ty = 2.0 * (z * fx - x * fz);
    const double tz = 2.0 * (x * fy - y * fx);
    const double ex = fx + w * tx + (y * tz - z * ty);
    const double ey = fy + w * ty + (z * tx - x * tz);
    const double ez = fz + w * tz + (x * ty - y * tx) - g;
    // The particle's position KF: predict, then the acceleration measurement.
    px[i] += vx[i] * kf_dt + ax[i] * kh;
    py[i] += vy[i] * kf_dt + ay[i] * kh;
    pz[i] += vz[i] * kf_dt + az[i] * kh;
    vx[i] += ax[i] * kf_dt;
    vy[i] += ay[i] * kf_dt;
    vz[i] += az[i] * kf_dt;
    const double ix = ex - ax[i];
    const double iy = ey - ay[i];
    const double iz = ez - az[i];
    px[i] += k0 * ix;
    py[i] += k0 * iy;
    pz[i] += k0 * iz;
    vx[i] += k1 * ix;
    vy[i] += k1 * iy;
    vz[i] += k1 * iz;
    ax[i] += k2 * ix;
    ay[i] += k2 * iy;
    az[i] += k2 * iz;
    // The calculated track integrates the same force open-loop (6-4, 6-5)...
    cpx[i] += cvx[i] * dt + ex * ch;
    cpy[i] += cvy[i] * dt + ey * ch;
    cpz[i] += cvz[i] * dt + ez * ch;
    cvx[i] += ex * dt;
    cvy[i] += ey * dt;
    cvz[i] += ez * dt;
    // ...and (6-10) accumulates its distance from the KF track.
    const double ddx = cpx[i] - px[i];
    const double ddy = cpy[i] - py[i];
    const double ddz = cpz[i] - pz[i];
    ape[i] += std::sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
  }
  if (still) {
    // The window is extended while stationary (Rule 6-4): nothing is compared,
    // and the calculated track restarts from the KF when motion resumes.
    ps.restart_calculated_tracks();
  }
}

double KfPf::tip_spread() const {
  // Mean squared distance of the particles' tips from their mean: the part of the
  // tip uncertainty the orientation spread makes (measured before resampling, when
  // the window has spread the particles most).
  const auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const Eigen::Vector3d& l = station_.tip_offset;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond qi(ps.q[0][i], ps.q[1][i], ps.q[2][i], ps.q[3][i]);
    const Eigen::Vector3d tip = Eigen::Vector3d(ps.p[0][i], ps.p[1][i], ps.p[2][i]) + qi * l;
    sum += tip;
    sum_sq += tip.squaredNorm();
  }
  const double count = static_cast<double>(n);
  return std::max(0.0, sum_sq / count - (sum / count).squaredNorm());
}

void KfPf::apply_process_noise(double dt) {
  // Process noise on ω (§5 choice): a zero-mean Gaussian rate of σ = noise/√Δt per
  // axis over Δt is a rotation of σ·√Δt. It is drawn once per noise period rather
  // than per IMU sample: the same random walk, a third of the normal deviates at
  // 285 Hz, and the particle loop stays free of them.
  st_.noise_elapsed_s += dt;
  if (st_.noise_elapsed_s < params_.noise_period_s) {
    return;
  }
  const double sigma = noise_scale() * params_.orientation_noise * std::sqrt(st_.noise_elapsed_s);
  st_.noise_elapsed_s = 0.0;
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  double* noise = st_.noise.data();
  for (std::size_t j = 0; j < 3 * n; ++j) {
    noise[j] = 0.5 * sigma * st_.random.normal();
  }
  double* qw = ps.q[0].data();
  double* qx = ps.q[1].data();
  double* qy = ps.q[2].data();
  double* qz = ps.q[3].data();
  for (std::size_t i = 0; i < n; ++i) {
    // q ⊗ [1, r/2] (r the small rotation), normalised.
    const double dx = noise[3 * i];
    const double dy = noise[3 * i + 1];
    const double dz = noise[3 * i + 2];
    double w = qw[i] - qx[i] * dx - qy[i] * dy - qz[i] * dz;
    double x = qw[i] * dx + qx[i] + qy[i] * dz - qz[i] * dy;
    double y = qw[i] * dy - qx[i] * dz + qy[i] + qz[i] * dx;
    double z = qw[i] * dz + qx[i] * dy - qy[i] * dx + qz[i];
    const double inv = 1.0 / std::sqrt(w * w + x * x + y * y + z * z);
    qw[i] = w * inv;
    qx[i] = x * inv;
    qy[i] = y * inv;
    qz[i] = z * inv;
  }
}

bool KfPf::check_contradiction(double min_innovation) {
  if (params_.contradiction_nis <= 0.0 || st_.window_elapsed_s <= 0.0) {
    return false;
  }
  const double updates = st_.window_elapsed_s / station_.position_period_s;
  // The expected innovation with the noise the samples themselves show (a motor running in
  // the air, a vibrating phone): the accelerometer-driven part of the position variance
  // grows with the specific force's variance, so vibration alone is no contradiction.
  const double model_force = params_.position.accel_noise_ms2 * params_.position.accel_noise_ms2;
  const double vibration = std::max(1.0, st_.refiner.force_variance / model_force);
  const double expected =
      st_.innovation_variance + (vibration - 1.0) * st_.riccati.covariance()(0, 0);
  const double nis = min_innovation / (expected * std::max(1.0, updates));
  const double alpha = std::min(1.0, st_.window_elapsed_s / params_.contradiction_time_s);
  st_.contradiction += alpha * (nis - st_.contradiction);
  // Only a cloud that claims to know its orientation, in one pool: an unknown
  // start's first window is choosing, and bolt hypotheses are resolved by bolts.
  if (!st_.orientation_known || st_.hypotheses.size() > 1) {
    return false;
  }
  // The balancer's horizontal acceleration turned far from the tracked one: a
  // wrong heading, whatever the noise (heading_consistency.hpp).
  if (heading_check_.contradicted(st_.heading_check)) {
    // Measured, not only refuted: the cloud is turned onto the balancer's heading
    // and the refiner starts again from it (a re-spread would choose among 20
    // headings by windows that a strong vibration makes poor judges).
    rotate_cloud(heading_check_.heading_error(st_.heading_check));
    st_.heading_anchored = false;
    seed_refiner_from_cloud(true);
    HeadingConsistency::clear(st_.heading_check);
    st_.contradiction = 0.0;
    ++st_.respreads;
    return true;
  }
  if (st_.contradiction <= params_.contradiction_nis) {
    return false;
  }
  respread_heading();
  return true;
}

void KfPf::apply_heading_check(double window_s) {
  auto& hc = st_.heading_check;
  // Only while nothing better has fixed the heading (an unknown start, a turn onto
  // the measured heading): once a known start, the holder or a bolt has, the cloud
  // and the refiner know it better than the check, whose estimate carries a few
  // degrees of the balancer's latency (a lag δ turns a curved motion by ω·δ).
  if (!st_.orientation_known || st_.heading_anchored || st_.hypotheses.size() > 1 ||
      !heading_check_.measures(hc)) {
    return;
  }
  // Each window end reuses the pairs of the last memory_s: the variance is taken
  // that many times larger, so the evidence counts about once.
  const double reuse = std::max(1.0, params_.heading_check.memory_s / window_s);
  const double sigma = heading_check_.heading_sigma(hc) * std::sqrt(reuse);
  const double gain = std::min(1.0, window_s / std::max(params_.heading_pull_time_s, 1e-9));
  const double applied = correct_heading(heading_check_.heading_error(hc), sigma, gain);
  HeadingConsistency::turned(hc, applied);
}

Eigen::Quaterniond KfPf::heading_reference() const {
  return st_.refiner.engaged ? st_.refiner.q : particle(st_.best);
}

void KfPf::respread_heading() {
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  measure_cloud();
  // (6-19) about the cloud's tilt: the specific force at rest in the tool frame.
  const Eigen::Vector3d down =
      st_.cloud_mean.conjugate() * Eigen::Vector3d(0.0, 0.0, station_.gravity);
  const double offset = 2.0 * std::numbers::pi * st_.random.uniform();
  const double w0 = 1.0 / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double yaw =
        offset + 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    const Eigen::Quaterniond q = tilt_and_yaw(down, yaw);
    ps.place(i, q, w0);
  }
  ps.restart_calculated_tracks();
  st_.window_elapsed_s = 0.0;
  st_.window_length_s = params_.first_window_unknown_s;
  st_.orientation_known = false;
  st_.heading_anchored = false;
  st_.refiner.engaged = false; // seeded again once the cloud has chosen
  st_.contradiction = 0.0;
  HeadingConsistency::clear(st_.heading_check);
  ++st_.respreads;
}

void KfPf::end_window() {
  const double ended_length_s = st_.window_length_s;
  const Eigen::Quaterniond reference_before = heading_reference();
  auto& ps = st_.particles;
  auto& next = st_.scratch;
  const std::size_t n = ps.size();
  if (check_contradiction(*std::min_element(ps.innovation.begin(), ps.innovation.end()))) {
    return;
  }

  st_.tip_spread_m2 = tip_spread();
  std::size_t new_best = 0;
  double best_pool_tape = 0.0;
  bool have_best = false;
  // Each hypothesis resamples within its own pool (§3); pools are contiguous.
  std::size_t begin = 0;
  while (begin < n) {
    std::size_t end = begin + 1;
    while (end < n && ps.hypothesis[end] == ps.hypothesis[begin]) {
      ++end;
    }
    const auto count = static_cast<double>(end - begin);
    double min_ape = ps.ape[begin];
    double sum_ape = 0.0;
    std::size_t argmin = begin;
    for (std::size_t i = begin; i < end; ++i) {
      sum_ape += ps.ape[i];
      if (ps.ape[i] < min_ape) {
        min_ape = ps.ape[i];
        argmin = i;
      }
    }
    double total = 0.0;
    if (params_.likelihood == KfPfLikelihood::Innovation) {
      double min_nis = ps.innovation[begin];
      for (std::size_t i = begin; i < end; ++i) {
        if (ps.innovation[i] < min_nis) {
          min_nis = ps.innovation[i];
          argmin = i;
        }
      }
      const double scale = 1.0 / (2.0 * st_.innovation_variance * params_.innovation_temperature);
      for (std::size_t i = begin; i < end; ++i) {
        // The prior weight (kept since the last resampling) times the likelihood.
        ps.weight[i] *= std::exp(-(ps.innovation[i] - min_nis) * scale);
        total += ps.weight[i];
      }
    } else {
      // (6-15): σ from the spread of APE, (mean − min)/3.
      const double sigma =
          std::max((sum_ape / count - min_ape) / 3.0, params_.likelihood_sigma_floor_m);
      for (std::size_t i = begin; i < end; ++i) {
        const double d = ps.ape[i] - min_ape;
        ps.weight[i] *= sigma > 0.0 ? std::exp(-d * d / (2.0 * sigma * sigma)) : 1.0;
        total += ps.weight[i];
      }
    }
    const double pool_mass = count / static_cast<double>(n);
    double sum_squares = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      sum_squares += ps.weight[i] * ps.weight[i];
    }
    // Effective sample size (Σw)²/Σw² (Kong, Liu & Wong 1994): while the weights
    // stay even, resampling would only throw diversity away; the particles keep
    // their weights and the window's likelihood multiplies them.
    const double ess = sum_squares > 0.0 ? total * total / sum_squares : 0.0;
    if (total > 0.0 && std::isfinite(total) && ess >= params_.resample_ess_fraction * count) {
      for (std::size_t j = begin; j < end; ++j) {
        next.copy_from(ps, j, j);
        next.weight[j] = ps.weight[j] / total * pool_mass;
        if (j == argmin) {
          const double pool_tape = ps.tape[argmin];
          if (!have_best || pool_tape < best_pool_tape) {
            have_best = true;
            best_pool_tape = pool_tape;
            new_best = j;
          }
        }
      }
      begin = end;
      continue;
    }
    if (!(total > 0.0) || !std::isfinite(total)) {
      // Every prior weight underflowed: the window's likelihood alone.
      total = static_cast<double>(end - begin);
      std::fill(ps.weight.begin() + static_cast<std::ptrdiff_t>(begin),
                ps.weight.begin() + static_cast<std::ptrdiff_t>(end), 1.0);
    }
    ++st_.resamplings;
    // Systematic resampling within [begin, end).
    const double step = total / count;
    double u = st_.random.uniform() * step;
    double cumulative = ps.weight[begin];
    std::size_t from = begin;
    bool best_copied = false;
    for (std::size_t j = begin; j < end; ++j) {
      while (cumulative < u && from + 1 < end) {
        ++from;
        cumulative += ps.weight[from];
      }
      next.copy_from(ps, from, j);
      next.weight[j] = pool_mass / count;
      if (from == argmin && !best_copied) {
        best_copied = true;
        const double pool_tape = ps.tape[argmin];
        if (!have_best || pool_tape < best_pool_tape) {
          have_best = true;
          best_pool_tape = pool_tape;
          new_best = j;
        }
      }
      u += step;
    }
    begin = end;
  }
  std::swap(st_.particles, st_.scratch);
  auto& fresh = st_.particles;
  for (std::size_t i = 0; i < n; ++i) {
    const double norm = std::sqrt(fresh.q[0][i] * fresh.q[0][i] + fresh.q[1][i] * fresh.q[1][i] +
                                  fresh.q[2][i] * fresh.q[2][i] + fresh.q[3][i] * fresh.q[3][i]);
    for (auto& c : fresh.q) {
      c[i] /= norm;
    }
    // (6-20): the window's APE joins the total, then the window restarts.
    fresh.tape[i] += fresh.ape[i];
    fresh.ape[i] = 0.0;
    fresh.innovation[i] = 0.0;
  }
  fresh.restart_calculated_tracks();
  st_.best = new_best;
  st_.window_elapsed_s = 0.0;
  st_.window_length_s = params_.window_s;
  // After a re-spread (gyro saturation) one window is not enough to trust the
  // heading again: valid once the re-spread's noise schedule has run out (the
  // windows have chosen over that much motion) or a bolt re-anchored it.
  if (st_.reacquiring &&
      st_.moving_time_s - st_.reacquire_start_s >= params_.unknown_noise_settle_s) {
    st_.reacquiring = false;
  }
  st_.orientation_known = !st_.reacquiring;
  check_refiner();
  // The window's end may have chosen another best particle, engaged or re-seeded the
  // refiner: the heading check's sums turn with the output they measure.
  HeadingConsistency::turned(st_.heading_check,
                             heading_of(heading_reference() * reference_before.conjugate()));
  apply_heading_check(ended_length_s);
}

void KfPf::update_imu(const ImuSample& sample) {
  const Eigen::Vector3d gyro = station_.imu_to_tool * to_eigen(sample.gyro);
  Eigen::Vector3d force = station_.imu_to_tool * to_eigen(sample.accel);
  double dt = 0.0;
  if (!st_.have_imu) {
    st_.t_first = sample.t;
    st_.t_last_imu_motion = sample.t - TimeNs{10'000'000'000}; // no disturbance yet
    st_.t_kf = sample.t;
  } else {
    dt = std::clamp(seconds(sample.t - st_.t_imu), 0.0, kMaxStep);
  }
  st_.have_imu = true;
  st_.t_imu = sample.t;
  st_.stationary = st_.rest.update_imu(sample.t, force, gyro - st_.gyro_bias); // Rule 6-4
  st_.imu_moving = st_.rest.imu_moving();
  // Tool in its holder (§4.4.2): seated ends a cycle, taken out starts one.
  const bool anchor =
      st_.holder.update(kfpf_holder_inputs(st_, gyro - st_.gyro_bias, force, sample.t));
  // Rundown hook: the tool controller's events, else the IMU (rundown_arbiter.hpp).
  st_.rundown.update_imu(sample.t, force, gyro);
  bool fastening_now = st_.rundown.onset();

  if (st_.phase == KfPfPhase::Uninitialised) {
    // A disturbance is IMU motion with gaps under kKnockGapS; one with tap_max_s of
    // moving samples (a knock rings for 10–20 ms), or any balancer motion, ends it.
    const bool in_disturbance = seconds(sample.t - st_.t_last_imu_motion) < kKnockGapS;
    if (st_.imu_moving) {
      if (!in_disturbance) {
        st_.disturbance_motion_s = 0.0;
        st_.disturbance_turn = Eigen::Quaterniond::Identity();
      }
      st_.t_last_imu_motion = sample.t;
      st_.disturbance_motion_s += dt;
    }
    if (st_.imu_moving || in_disturbance) {
      // What the tool turned through since the disturbance began: if it proves to
      // be the start of the motion, the tracking starts from it.
      const Eigen::Vector3d rate = st_.initial_rest.corrected(gyro);
      st_.disturbance_turn =
          (st_.disturbance_turn * rotation_vector_to_quaternion(rate * dt)).normalized();
    }
    const bool disturbed = st_.imu_moving || in_disturbance;
    // A rundown's vibration starts like a knock: its onset waits for the
    // disturbance to prove longer than one, and is dropped with a knock.
    st_.pending_fastening = disturbed && (st_.pending_fastening || fastening_now);
    if (st_.translating || (disturbed && st_.disturbance_motion_s >= params_.tap_max_s)) {
      st_.initial_rest_over = true; // the tool moves: no knock lasts this long
    }
    if (st_.init.mode != InitMode::Known) {
      // In case the start finds no rest: the tilt from the motion, from the first sample.
      attitude_.add_imu(st_.attitude, gyro, force, sample.t, dt);
    }
    // Rule 6-1: sum the rates, output ω = 0 (a knock and its ringing left out).
    if (st_.initial_rest.update(sample.t, gyro, force, disturbed, st_.initial_rest_over)) {
      publish(sample.t);
      return;
    }
    if (st_.init.mode == InitMode::Holder && !started_in_holder()) {
      st_.init.mode = InitMode::Unknown; // not in its holder: nothing is known of the pose
    }
    Eigen::Vector3d mean_force = st_.initial_rest.mean_force();
    Eigen::Vector3d bias = st_.initial_rest.bias(); // Rule 6-2
    std::optional<AttitudeFromMotionResult> fit;
    if (start_without_rest()) {
      if (!attitude_.ready(st_.attitude)) {
        publish(sample.t);
        return;
      }
      // The tilt and the bias are the motion's; what the tool turned through is in
      // the attitude already.
      fit = attitude_.solve(st_.attitude);
      bias = fit->gyro_bias;
      st_.bias_from_motion = true;
      st_.gyro_bias_sigma = fit->gyro_bias_sigma;
      st_.disturbance_turn = Eigen::Quaterniond::Identity();
    }
    finish_initialisation(mean_force, bias, fit ? &*fit : nullptr);
    fastening_now = fastening_now || st_.pending_fastening;
    st_.pending_fastening = false;
  }
  if (anchor) {
    anchor_particles(st_, st_.holder, station_, params_); // (4-30): heading known again
    st_.reacquiring = false; // the seat re-anchors a heading lost to gyro saturation too
    seed_refiner_from_cloud(true);
    heading_observed();
    HeadingConsistency::clear(st_.heading_check);
  }

  // Gyro saturation: not valid while clipped, re-spread when back in range.
  const bool clipped = track_saturation(to_eigen(sample.gyro));
  if (clipped) {
    st_.saturated_time_s += dt;
    if (params_.saturation_rate_margin * station_.gyro_range * st_.saturated_time_s >
        params_.saturation_valid_max_rad) {
      st_.orientation_known = false;
    }
  } else if (st_.saturated) {
    respread_after_saturation();
  }
  st_.saturated = clipped;

  Eigen::Vector3d omega = gyro - st_.gyro_bias; // Rule 6-3
  if (station_.lever_arm.squaredNorm() > 0.0 && dt > 0.0) {
    // The IMU sits at r from the tracked point: remove the centripetal and
    // tangential terms so the force is the tracked point's.
    const Eigen::Vector3d& r = station_.lever_arm;
    const Eigen::Vector3d alpha = (omega - st_.previous_gyro) / dt;
    force -= omega.cross(omega.cross(r)) + alpha.cross(r);
  }
  st_.previous_gyro = omega;
  // A knock on the case (BROAD's tapping trials): an impulse no hand makes, shown
  // by its jerk. Its force is not the tool's motion: the last force before it
  // stands in, and the KF takes no acceleration measurement, until it has rung out.
  if (dt > 0.0 && st_.have_force &&
      (force - st_.previous_force).cwiseAbs().maxCoeff() > params_.impulse_jerk * dt) {
    st_.knocked_until = sample.t + from_seconds(params_.impulse_hold_s);
  }
  st_.have_force = true;
  st_.previous_force = force;
  st_.knocked = sample.t < st_.knocked_until;
  const Eigen::Vector3d measured_force = force;
  if (st_.knocked) {
    force = st_.last_steady_force;
  } else {
    st_.last_steady_force = force;
  }
  // During a rundown the bit is seated in the bolt: the tool is held in the pose
  // the bolt fixes (§4), and the gyro sees the motor's vibration. Integrating it
  // walked the heading ~0.7° off in a 2 s rundown; hold it, as Rule 6-4 does at rest.
  // Only where a bolt can be: a knock on the case looks like a rundown's onset to
  // Rules 5-4..5-7, and holding ω then would freeze a tool that is turning.
  if (fastening_now) {
    gate_candidates(corrected_reading(st_), station_,
                    station_.position_max_error + params_.manufacturing_uncertainty_m,
                    st_.candidates);
    st_.fastening_at_bolt = !st_.candidates.empty();
  }
  st_.on_bolt =
      params_.hold_on_bolt && st_.rundown.active() && st_.have_position && st_.fastening_at_bolt;
  if (st_.stationary || st_.on_bolt) {
    omega.setZero(); // Rule 6-4
  }
  step_particles(omega, force, dt, sample.t);
  // The refiner estimates its own gyro bias: it takes the reading (tool frame). It
  // measures the samples' noise before it is engaged too. It takes the force as
  // measured, a knock's too: on BROAD's real tapping trials a knock moves the
  // hand-held tool, and integrating its impulse (its noise covered by the samples'
  // own consistency) tracked better than holding the force before it (25: 0.87° →
  // 0.43°). The particles keep the hold: their windows compare tracks, and a knock's
  // ringing is not a track.
  refiner_.predict(st_.refiner, gyro, measured_force, station_.gravity, dt,
                   st_.stationary || st_.on_bolt, !st_.on_bolt);
  {
    // Against the output's orientation, or the window's first particle while the
    // cloud is still choosing (it measures that particle's heading error, and so the
    // heading itself).
    const Eigen::Quaterniond q = heading_reference();
    heading_check_.add_acceleration(
        st_.heading_check, q * measured_force - Eigen::Vector3d(0.0, 0.0, station_.gravity),
        sample.t, dt);
  }
  if (st_.orientation_known) {
    const Eigen::Quaterniond q = heading_reference();
    if (sample.has_mag && params_.magnetometer.enabled) {
      if (st_.heading_anchored) {
        magnetic_.learn(st_.magnetometer); // the field's reference, once
      }
      // Where the balancer sees the heading (horizontal acceleration), it is the
      // better judge: a field near steel or a motor's magnet is disturbed in ways
      // the norm and dip do not always show (BROAD 26, a vibrating phone: 0.80° →
      // 4.6° with the field used throughout).
      const auto correction =
          magnetic_.add(st_.magnetometer, q, station_.imu_to_tool * to_eigen(sample.mag), dt);
      if (correction && !heading_check_.judged(st_.heading_check)) {
        const double gain = std::min(1.0, params_.magnetometer.period_s /
                                              std::max(params_.heading_pull_time_s, 1e-9));
        const double applied =
            correct_heading(*correction, params_.magnetometer.heading_sigma_rad, gain);
        HeadingConsistency::turned(st_.heading_check, applied);
        heading_observed(); // the field has seen the heading
      }
    }
  }
  if (!st_.stationary && !st_.on_bolt && (st_.imu_moving || st_.translating)) {
    st_.window_elapsed_s += dt;
    st_.moving_time_s += dt;
  }
  track_heading_observation(dt);
  if (st_.window_elapsed_s >= st_.window_length_s && !st_.saturated) {
    end_window();
  }
  if (fastening_now && st_.have_position) {
    const std::size_t before = st_.events.size();
    identify_fastened_bolt(st_, station_, params_, sample.t, st_.events,
                           st_.rundown.enabled_bolt()); // rundown hook: the enabled bolt as prior
    if (st_.events.size() > before && st_.events.back().bolt != kNoBolt) {
      // The bolt fixed the cloud (§4): the refiner starts again from it.
      seed_refiner_from_cloud(true);
      heading_observed();
      HeadingConsistency::clear(st_.heading_check);
    }
  }
  publish(sample.t);
}

void KfPf::update_position(const PositionSample& sample) {
  if (!sample.valid) {
    return;
  }
  st_.rundown.update_position(sample.t, to_eigen(sample.p)); // rundown hook
  // Rule 6-4 (position part): still within the sensor's error of its mean.
  if (st_.rest.update_position(sample.t, to_eigen(sample.p))) {
    st_.stationary = false;
    st_.initial_rest_over = true; // the balancer saw the tool move: no knock does that
  }
  if (!st_.have_translation_ref ||
      seconds(sample.t - st_.t_translation_ref) >= params_.translation_period_s) {
    const double period = seconds(sample.t - st_.t_translation_ref);
    st_.translating = st_.have_translation_ref &&
                      (to_eigen(sample.p) - st_.translation_ref).cwiseAbs().maxCoeff() >
                          params_.translation_speed_ms * period;
    st_.translation_ref = to_eigen(sample.p);
    st_.t_translation_ref = sample.t;
    st_.have_translation_ref = true;
  }
  // A gap in the readings is time the error wandered unseen (up to a minute).
  const double reading_dt =
      st_.have_position ? std::clamp(seconds(sample.t - st_.t_last_position), 0.0, 60.0) : 0.0;
  st_.have_position = true;
  st_.last_position = to_eigen(sample.p);
  st_.t_last_position = sample.t;
  if (st_.balancer_drift.active()) {
    // Held on a bolt through a rundown the tool is at rest too (hold_on_bolt).
    track_balancer_drift(st_, station_, st_.holder, to_eigen(sample.p),
                         st_.stationary || st_.on_bolt, reading_dt);
  }
  if (st_.phase != KfPfPhase::Tracking) {
    if (st_.init.mode != InitMode::Known) {
      attitude_.add_position(st_.attitude, corrected_reading(st_), sample.t);
    }
    return;
  }
  const Eigen::Vector3d reading = corrected_reading(st_);
  heading_check_.add_position(st_.heading_check, reading, sample.t);
  const double dt = std::clamp(seconds(sample.t - st_.t_kf), 0.0, kMaxStep);
  st_.riccati.predict(dt);
  predict_means(dt);
  st_.t_kf = std::max(st_.t_kf, sample.t);
  st_.innovation_variance = st_.riccati.covariance()(0, 0) +
                            params_.position.position_noise_m * params_.position.position_noise_m;
  const PositionGain k = st_.riccati.update_position();
  refiner_.update_position(st_.refiner, reading);
  auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const bool moving = !st_.stationary && !st_.on_bolt;
  for (std::size_t c = 0; c < 3; ++c) {
    const double z = reading[static_cast<Eigen::Index>(c)];
    double* p = ps.p[c].data();
    double* v = ps.v[c].data();
    double* a = ps.a[c].data();
    double* innovation = ps.innovation.data();
    for (std::size_t i = 0; i < n; ++i) {
      const double e = z - p[i];
      if (moving) {
        innovation[i] += e * e;
      }
      p[i] += k[0] * e;
      v[i] += k[1] * e;
      a[i] += k[2] * e;
    }
  }
}

void KfPf::publish(TimeNs t) {
  st_.out.t = t;
  st_.out.in_holder = st_.holder.seated();
  st_.out.stationary = st_.stationary;
  st_.out.fastening = st_.rundown.active(); // rundown hook
  if (st_.phase != KfPfPhase::Tracking) {
    st_.out.valid = false;
    if (st_.have_position) {
      set_pose(st_.out, to_eigen(st_.out.orientation), st_.last_position, station_.tip_offset);
    }
    return;
  }
  const auto& ps = st_.particles;
  const std::size_t n = ps.size();
  const std::size_t b = st_.best;
  Eigen::Quaterniond q(ps.q[0][b], ps.q[1][b], ps.q[2][b], ps.q[3][b]);
  Eigen::Vector3d p(ps.p[0][b], ps.p[1][b], ps.p[2][b]);
  if (params_.output == KfPfOutput::WeightedMean) {
    q = ps.mean_orientation(b);
    Eigen::Vector3d psum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      psum += ps.weight[i] * Eigen::Vector3d(ps.p[0][i], ps.p[1][i], ps.p[2][i]);
    }
    p = psum;
  }
  if (st_.refiner.engaged) {
    q = st_.refiner.q;
    p = st_.refiner.p;
  }
  set_pose(st_.out, q, p, station_.tip_offset);
  st_.out.valid = st_.orientation_known && !st_.heading_unobserved;
  st_.out.heading_unobserved = st_.orientation_known && st_.heading_unobserved;
  st_.out.tip_sigma = std::sqrt(st_.tip_spread_m2 + st_.riccati.covariance()(0, 0));
  describe_hypotheses(st_, station_, st_.out);
}

void KfPf::update_tool(const ToolRunEvent& event) {
  st_.rundown.update_tool(event); // rundown hook
}

void KfPf::take_events(std::vector<BoltEvent>& out) {
  for (auto& e : st_.events) {
    out.push_back(std::move(e));
  }
  st_.events.clear();
}

} // namespace fastrack::fusion

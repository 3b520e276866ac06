// Error-state EKF baseline (tracker_ekf.hpp). Error dynamics with a fixed-frame
// attitude error (Solà, "Quaternion kinematics for the error-state Kalman
// filter", 2017, §7, global-error form):
//   δṗ = δv,  δv̇ = −[C(f − b_a)]× δθ − C δb_a,  δθ̇ = −C δb_g,  δḃ = w.
#include <fastrack/fusion/detectors/holder_start.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/holder_anchor.hpp>
#include <fastrack/fusion/trackers/tracker_ekf.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

namespace {
using Mat15 = Eigen::Matrix<double, 15, 15>;
constexpr double kMaxStep = 0.1;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}
} // namespace

Ekf::Ekf(const StationModel& station, const EkfParams& params)
    : station_(station)
    , params_(params)
    , holder_(station) {
  reset(TrackerInit{});
}

void Ekf::reset(const TrackerInit& init) {
  init_ = init;
  if (init_.mode == InitMode::Holder) {
    if (!station_.holder) {
      throw std::invalid_argument("ekf: --init holder needs a [tool] holder in the station");
    }
    init_.orientation = station_.holder->orientation;
    init_.position = station_.holder->tip - station_.holder->orientation * station_.tip_offset;
  }
  st_ = EkfState();
  st_.initial_rest = InitialRestEstimator(InitialRestParams{params_.bias_time_s, false});
  holder_.reset();
  out_ = TrackState{};
  out_.orientation = to_quat(init_.orientation);
}

void Ekf::initialise() {
  st_.gyro_bias = st_.initial_rest.bias();
  const Eigen::Vector3d mean_force = st_.initial_rest.mean_force();
  if (init_.mode == InitMode::Holder &&
      !rest_was_in_holder(station_, mean_force,
                          st_.have_position ? std::optional(st_.last_position) : std::nullopt)) {
    init_.mode = InitMode::Unknown; // not in its holder (a restart): the pose is not known
  }
  const bool unknown = init_.mode == InitMode::Unknown;
  st_.q = unknown ? tilt_and_yaw(mean_force, 0.0) : init_.orientation;
  st_.p = st_.have_position ? st_.last_position : init_.position.value_or(Eigen::Vector3d::Zero());
  st_.v.setZero();
  st_.accel_bias.setZero();
  st_.cov.setZero();
  const double pos0 = params_.position_noise_m;
  st_.cov.block<3, 3>(0, 0).diagonal().setConstant(pos0 * pos0);
  st_.cov.block<3, 3>(3, 3).diagonal().setConstant(0.01);
  const double att = params_.known_init_sigma;
  st_.cov.block<3, 3>(6, 6).diagonal().setConstant(att * att);
  if (unknown) {
    st_.cov(6, 6) = st_.cov(7, 7) = 0.02 * 0.02;
    st_.cov(8, 8) = params_.unknown_yaw_sigma * params_.unknown_yaw_sigma;
  }
  const double bg = params_.initial_gyro_bias_sigma;
  st_.cov.block<3, 3>(9, 9).diagonal().setConstant(bg * bg);
  const double ba = params_.estimate_accel_bias ? params_.initial_accel_bias_sigma : 0.0;
  st_.cov.block<3, 3>(12, 12).diagonal().setConstant(ba * ba);
  st_.initialised = true;
}

void Ekf::update_imu(const ImuSample& sample) {
  const Eigen::Vector3d gyro = station_.imu_to_tool * to_eigen(sample.gyro);
  Eigen::Vector3d force = station_.imu_to_tool * to_eigen(sample.accel);
  double dt = 0.0;
  if (!st_.have_imu) {
    st_.t_first = sample.t;
  } else {
    dt = std::clamp(seconds(sample.t - st_.t_imu), 0.0, kMaxStep);
  }
  st_.have_imu = true;
  st_.t_imu = sample.t;
  if (!st_.initialised) {
    if (st_.initial_rest.update(sample.t, gyro, force)) {
      publish(sample.t);
      return;
    }
    initialise();
  }
  const Eigen::Vector3d omega = gyro - st_.gyro_bias;
  if (station_.lever_arm.squaredNorm() > 0.0) {
    force -= omega.cross(omega.cross(station_.lever_arm));
  }
  const Eigen::Matrix3d c = st_.q.toRotationMatrix();
  const Eigen::Vector3d f_fixed = c * (force - st_.accel_bias);
  const Eigen::Vector3d acc = f_fixed - Eigen::Vector3d(0.0, 0.0, station_.gravity);
  st_.p += st_.v * dt + 0.5 * acc * dt * dt;
  st_.v += acc * dt;
  st_.q = integrate_body_rate(st_.q, omega, dt);

  Mat15 f = Mat15::Identity();
  f.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity() * dt;
  f.block<3, 3>(3, 6) = -skew(f_fixed) * dt;
  f.block<3, 3>(6, 9) = -c * dt;
  if (params_.estimate_accel_bias) {
    f.block<3, 3>(3, 12) = -c * dt;
  }
  Mat15 q = Mat15::Zero();
  q.block<3, 3>(3, 3).diagonal().setConstant(params_.accel_noise * params_.accel_noise * dt);
  q.block<3, 3>(6, 6).diagonal().setConstant(params_.gyro_noise * params_.gyro_noise * dt);
  q.block<3, 3>(9, 9).diagonal().setConstant(params_.gyro_bias_walk * params_.gyro_bias_walk * dt);
  if (params_.estimate_accel_bias) {
    q.block<3, 3>(12, 12).diagonal().setConstant(params_.accel_bias_walk * params_.accel_bias_walk *
                                                 dt);
  }
  st_.cov = f * st_.cov * f.transpose() + q;
  // Tool in its holder (§4.4.2): seated ends a cycle; the seat re-anchors the attitude.
  HolderInputs seat;
  seat.t = sample.t;
  seat.force = force;
  seat.rate = omega;
  seat.have_position = st_.have_position;
  seat.position = st_.last_position;
  seat.orientation = st_.q;
  if (holder_.update_with_own_stillness(seat)) {
    anchor_ekf(st_, holder_); // (4-30)
  }
  publish(sample.t);
}

void Ekf::update_position(const PositionSample& sample) {
  if (!sample.valid) {
    return;
  }
  st_.have_position = true;
  st_.last_position = to_eigen(sample.p);
  if (!st_.initialised) {
    return;
  }
  // H = [I 0 0 0 0]: the innovation covariance is the position block plus R.
  const double r = params_.position_noise_m * params_.position_noise_m;
  const Eigen::Matrix3d s = st_.cov.block<3, 3>(0, 0) + r * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 15, 3> k = st_.cov.block<15, 3>(0, 0) * s.inverse();
  const Eigen::Vector3d innovation = to_eigen(sample.p) - st_.p;
  Eigen::Matrix<double, 15, 1> dx = k * innovation;
  if (!params_.estimate_accel_bias) {
    dx.segment<3>(12).setZero();
  }
  Mat15 ikh = Mat15::Identity();
  ikh.block<15, 3>(0, 0) -= k;
  // Joseph form keeps the covariance symmetric and positive.
  st_.cov = ikh * st_.cov * ikh.transpose() + k * (r * Eigen::Matrix3d::Identity()) * k.transpose();
  st_.p += dx.segment<3>(0);
  st_.v += dx.segment<3>(3);
  st_.q = (rotation_vector_to_quaternion(dx.segment<3>(6)) * st_.q).normalized();
  st_.gyro_bias += dx.segment<3>(9);
  st_.accel_bias += dx.segment<3>(12);
}

void Ekf::publish(TimeNs t) {
  out_.t = t;
  out_.in_holder = holder_.seated();
  if (!st_.initialised) {
    out_.valid = false;
    if (st_.have_position) {
      set_pose(out_, to_eigen(out_.orientation), st_.last_position, station_.tip_offset);
    }
    return;
  }
  set_pose(out_, st_.q, st_.p, station_.tip_offset);
  out_.tip_sigma = std::sqrt(st_.cov.block<3, 3>(0, 0).trace());
  out_.valid = init_.mode != InitMode::Unknown || st_.cov(8, 8) < 0.1;
}

} // namespace fastrack::fusion

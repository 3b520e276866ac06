// Stationary pose finder for calibration recordings (thesis §3.4).
#include <fastrack/fusion/calibration/calibration_pose_finder.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

std::size_t window_capacity(const CalibrationPoseFinderParams& p) {
  const double n = std::ceil(p.window_s * p.rate_hz);
  return n < 2.0 ? 2 : static_cast<std::size_t>(n);
}

} // namespace

double pose_separation_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm();
  const double nb = b.norm();
  if (na == 0.0 || nb == 0.0) {
    return 180.0;
  }
  // atan2 of |a×b| and a·b stays accurate for small angles, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

CalibrationPoseFinder::CalibrationPoseFinder(const CalibrationPoseFinderParams& params)
    : params_(params)
    , window_(window_capacity(params)) {
  poses_.reserve(params_.max_poses);
}

void CalibrationPoseFinder::reset_state() {
  state_ = {};
  window_.clear();
  still_run_ = 0;
  poses_.clear();
}

std::size_t CalibrationPoseFinder::still_samples() const {
  return still_run_;
}

bool CalibrationPoseFinder::window_still() const {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < window_.size(); ++i) {
    mean += to_eigen(window_[i].accel);
  }
  mean /= static_cast<double>(window_.size());
  for (std::size_t i = 0; i < window_.size(); ++i) {
    if ((to_eigen(window_[i].accel) - mean).cwiseAbs().maxCoeff() >= params_.accel_noise) {
      return false;
    }
    if (params_.gyro_max > 0.0 && window_[i].gyro.norm() >= params_.gyro_max) {
      return false;
    }
  }
  return true;
}

void CalibrationPoseFinder::update(const ImuSample& sample) {
  window_.push(sample);
  // Cheap pre-check on the newest sample so a moving sensor costs one comparison.
  const bool newest_quiet =
      params_.gyro_max <= 0.0 || to_eigen(sample.gyro).norm() < params_.gyro_max;
  if (newest_quiet && still_run_ > 0 && state_.open.samples > 0) {
    const Eigen::Vector3d mean = state_.sum_accel / static_cast<double>(state_.open.samples);
    if ((to_eigen(sample.accel) - mean).cwiseAbs().maxCoeff() < params_.accel_noise) {
      ++still_run_;
    } else {
      still_run_ = 0;
    }
  } else {
    still_run_ = newest_quiet ? 1 : 0;
  }

  const bool still = window_.full() && newest_quiet && window_still();
  if (still) {
    if (!state_.in_pose) {
      // Open a pose with the whole still window (averages grow while still).
      state_.in_pose = true;
      state_.open = {};
      state_.sum_accel.setZero();
      state_.sum_gyro.setZero();
      for (std::size_t i = 0; i < window_.size(); ++i) {
        state_.sum_accel += to_eigen(window_[i].accel);
        state_.sum_gyro += to_eigen(window_[i].gyro);
      }
      state_.open.samples = window_.size();
      state_.open.t_begin = window_[0].t;
    } else {
      state_.sum_accel += to_eigen(sample.accel);
      state_.sum_gyro += to_eigen(sample.gyro);
      ++state_.open.samples;
    }
    state_.open.t_end = sample.t;
  } else if (state_.in_pose) {
    close_pose();
  }
  if (!state_.in_pose) {
    // Track the running mean of the candidate stretch for still_samples().
    if (still_run_ <= 1) {
      state_.sum_accel = to_eigen(sample.accel);
      state_.open.samples = 1;
    } else {
      state_.sum_accel += to_eigen(sample.accel);
      ++state_.open.samples;
    }
  }
}

void CalibrationPoseFinder::finish() {
  if (state_.in_pose) {
    close_pose();
  }
}

void CalibrationPoseFinder::close_pose() {
  CalibrationPose pose = state_.open;
  pose.mean_accel = state_.sum_accel / static_cast<double>(pose.samples);
  pose.mean_gyro = state_.sum_gyro / static_cast<double>(pose.samples);
  state_.in_pose = false;
  state_.open = {};
  state_.sum_accel.setZero();
  state_.sum_gyro.setZero();
  still_run_ = 0;
  for (auto& existing : poses_) {
    if (pose_separation_deg(existing.mean_accel, pose.mean_accel) < params_.min_separation_deg) {
      if (pose.samples > existing.samples) {
        existing = pose; // the same face held again, longer: keep the better average
      }
      return;
    }
  }
  if (poses_.size() < params_.max_poses) {
    poses_.push_back(pose);
  }
}

} // namespace fastrack::fusion

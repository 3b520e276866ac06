// Tool seated in its holder (holder_watch.hpp; thesis §4.4.2, Rule 4-3).
#include <fastrack/fusion/detectors/holder_watch.hpp>

#include <algorithm>

namespace fastrack::fusion {

namespace {

ImuStationaryParams stillness_for(const StationModel& station) {
  ImuStationaryParams p;
  p.gravity = station.gravity;
  p.rate_hz = station.imu_rate_hz;
  return p;
}

HolderParams tilt_for(HolderParams p, const StationModel& station) {
  p.gravity = station.gravity;
  return p;
}

} // namespace

HolderWatch::HolderWatch(const StationModel& station, const HolderWatchParams& params)
    : params_(params)
    , tip_offset_(station.tip_offset)
    , still_(stillness_for(station)) {
  params_.tilt = tilt_for(params_.tilt, station);
  if (station.holder) {
    holder_tip_ = station.holder->tip;
    detector_.emplace(*station.holder, station.tip_offset, params_.tilt);
  }
}

void HolderWatch::reset() {
  state_ = HolderWatchState{};
  still_.reset_state();
}

bool HolderWatch::seating_conditions(const HolderInputs& in, HolderResult& pose) const {
  if (!detector_ || !in.stationary || (!in.have_position && params_.need_position)) {
    return false;
  }
  // Rule 4-3 (holder): the tilt of the seat, and φ from the horizontal force (4-29).
  const HolderResult h = detector_->evaluate(true, in.mean_force, in.orientation);
  if (!h.in_holder || in.mean_force.squaredNorm() <= 0.0) {
    return false;
  }
  // (4-30) with the tilt the averaged gravity gives (the smallest turn that puts the
  // measured specific force on the vertical; heading and φ kept).
  const Eigen::Vector3d up = h.orientation * in.mean_force.normalized();
  const Eigen::Quaterniond q =
      (Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()) * h.orientation)
          .normalized();
  // The tip the tracked point gives in that pose, tip = P + C·L (5-1): independent of
  // the tracker's own heading, which is what the holder is there to repair.
  const Eigen::Vector3d tip = in.position + q * tip_offset_;
  if (in.have_position && (tip - holder_tip_).norm() > params_.radius_m) {
    return false;
  }
  pose = h;
  pose.orientation = q;
  pose.position = holder_tip_ - q * tip_offset_;
  return true;
}

bool HolderWatch::leaving(const HolderInputs& in, double dt) {
  if (in.have_position) {
    const Eigen::Vector3d tip = in.position + state_.pose.orientation * tip_offset_;
    if ((tip - holder_tip_).norm() > params_.radius_m) {
      return true;
    }
    if ((in.position - state_.rest_position).cwiseAbs().maxCoeff() > params_.leave_distance_m) {
      return true; // lifted: faster than the balancer's slow error moves the average
    }
    state_.rest_position +=
        std::min(1.0, dt / params_.rest_average_s) * (in.position - state_.rest_position);
  } else if (params_.need_position) {
    return true; // no balancer, no claim about where the tool is
  }
  // Motion: the tracker's stationary state lags by its still time; this does not.
  return in.rate.cwiseAbs().maxCoeff() > params_.leave_rate ||
         (in.force - state_.seated_force).cwiseAbs().maxCoeff() > params_.leave_force;
}

bool HolderWatch::update(const HolderInputs& in) {
  if (!detector_) {
    return false;
  }
  const double dt = std::max(0.0, seconds(in.t - state_.t_last));
  state_.t_last = in.t;
  if (state_.seated) {
    const bool left = leaving(in, dt);
    if (left) {
      state_.seated = false;
      state_.candidate = false;
      return false;
    }
    HolderResult pose;
    if (seating_conditions(in, pose)) {
      state_.pose = pose; // the mean has grown: a better φ and tilt
      state_.seated_force = in.mean_force;
    }
    if (seconds(in.t - state_.last_anchor) >= params_.reanchor_period_s) {
      state_.last_anchor = in.t;
      return true;
    }
    return false;
  }
  HolderResult pose;
  if (!seating_conditions(in, pose)) {
    state_.candidate = false;
    return false;
  }
  if (!state_.candidate) {
    state_.candidate = true;
    state_.candidate_since = in.t;
  }
  if (seconds(in.t - state_.candidate_since) < params_.seat_time_s) {
    return false; // debounce: a pause beside the holder is no seating
  }
  state_.seated = true;
  state_.pose = pose;
  state_.seated_force = in.mean_force;
  state_.rest_position = in.position;
  state_.last_anchor = in.t;
  return true;
}

bool HolderWatch::update_with_own_stillness(HolderInputs in) {
  if (!detector_) {
    return false; // no holder: not even the detector's cost
  }
  in.stationary = still_.update(in.t, in.force, in.rate); // Rule 4-1
  in.mean_force = still_.mean_accel();
  return update(in);
}

} // namespace fastrack::fusion

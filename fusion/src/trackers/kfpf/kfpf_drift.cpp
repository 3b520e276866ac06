// The KF-PF's use of the balancer error estimate (kfpf_drift.hpp).
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/bolt_identification.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_drift.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

namespace {

/// The particles' weighted mean orientation and their spread about it (weighted
/// mean squared angle), rad².
Eigen::Quaterniond mean_orientation(const ParticleArrays& ps, std::size_t centre_index,
                                    double& spread) {
  const Eigen::Quaterniond mean = ps.mean_orientation(centre_index);
  spread = 0.0;
  double total = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Eigen::Quaterniond qi(ps.q[0][i], ps.q[1][i], ps.q[2][i], ps.q[3][i]);
    const double angle = qi.angularDistance(mean);
    spread += ps.weight[i] * angle * angle;
    total += ps.weight[i];
  }
  spread = total > 0.0 ? spread / total : 0.0;
  return mean;
}

/// The estimate moved by `change`: every particle's corrected point moves by −change.
void shift_particles(KfPfState& st, const Eigen::Vector3d& change) {
  auto& ps = st.particles;
  for (std::size_t c = 0; c < 3; ++c) {
    const double d = change[static_cast<Eigen::Index>(c)];
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ps.p[c][i] -= d;
      ps.pc[c][i] -= d;
    }
  }
}

} // namespace

Eigen::Vector3d corrected_reading(const KfPfState& st) {
  return st.last_position - st.balancer_drift.offset();
}

Eigen::Vector3d seat_point(const StationModel& station) {
  // The seat's pose as built (choice): neither the tilt from the averaged gravity
  // nor the play φ the horizontal force shows (4-29), whose accelerometer errors
  // (≈1° before calibration) move the point by 165 mm·1°, more than a seat does.
  return station.holder->tip - station.holder->orientation * station.tip_offset;
}

void track_balancer_drift(KfPfState& st, const StationModel& station, const HolderWatch& holder,
                          const Eigen::Vector3d& reading, bool at_rest, double dt) {
  auto& drift = st.balancer_drift;
  const Eigen::Vector3d before = drift.offset();
  drift.predict(dt);
  const bool seated = holder.seated() && station.holder;
  if ((at_rest || seated) && !st.rest_broken) {
    if (!drift.measure_at_rest(reading)) {
      // The reading left the rest point: moving, whatever the stillness says. No
      // new rest until the stillness has ended and begun again.
      st.rest_broken = true;
      drift.end_rest();
    } else if (seated && !st.seat_measured) {
      drift.seat(seat_point(station));
      st.seat_measured = true;
    }
  } else if (!at_rest && !seated) {
    st.rest_broken = false;
    drift.end_rest();
  }
  if (!seated) {
    st.seat_measured = false;
  }
  shift_particles(st, drift.offset() - before);
}

bool correct_drift_at_bolt(KfPfState& st, const StationModel& station, const KfPfParams& params,
                           BoltIndex bolt) {
  auto& ps = st.particles;
  double spread = 0.0;
  const Eigen::Quaterniond q = mean_orientation(ps, st.best, spread);
  const Eigen::Vector3d lever = q * station.tip_offset;
  const Eigen::Vector3d residual =
      station.bolts[static_cast<std::size_t>(bolt)].position - (corrected_reading(st) + lever);
  const double tilt =
      std::max(spread, params.orientation_sigma_floor * params.orientation_sigma_floor);
  const double heading = std::max(spread, params.heading_sigma_floor * params.heading_sigma_floor);
  const Eigen::Matrix3d orientation_cov = Eigen::Vector3d(tilt, tilt, heading).asDiagonal();
  const Eigen::Vector3d before = st.balancer_drift.offset();
  const auto fix = st.balancer_drift.fix_at_bolt(residual, lever, orientation_cov);
  if (!fix) {
    return false;
  }
  shift_particles(st, st.balancer_drift.offset() - before);
  // The same rotation for every particle, then the small re-spread of §4.
  const Eigen::Quaterniond turn = rotation_vector_to_quaternion(fix->rotation);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Eigen::Quaterniond qi(ps.q[0][i], ps.q[1][i], ps.q[2][i], ps.q[3][i]);
    restart_at_bolt(st, i, turn * qi, params);
  }
  return true;
}

} // namespace fastrack::fusion

// Re-anchoring at the holder (holder_anchor.hpp).
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/holder_anchor.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

HolderInputs kfpf_holder_inputs(const KfPfState& st, const Eigen::Vector3d& rate,
                                const Eigen::Vector3d& force, TimeNs t) {
  HolderInputs in;
  in.t = t;
  in.stationary = st.stationary;
  in.mean_force = st.rest.mean_accel();
  in.force = force;
  in.rate = rate;
  in.have_position = st.have_position;
  in.position = st.last_position;
  if (st.phase == KfPfPhase::Tracking && st.best < st.particles.size()) {
    const auto& q = st.particles.q;
    in.orientation = Eigen::Quaterniond(q[0][st.best], q[1][st.best], q[2][st.best], q[3][st.best]);
  }
  return in;
}

void anchor_particles(KfPfState& st, const HolderWatch& holder, const StationModel& station,
                      const KfPfParams& params) {
  auto& ps = st.particles;
  const std::size_t n = ps.size();
  const Eigen::Quaterniond centre = holder.pose().orientation;
  const double phi = holder.params().phi_sigma;
  const double tilt = holder.params().tilt_sigma;
  const double w0 = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Quaterniond q = centre;
    if (i > 0) { // particle 0 is the pose itself
      const Eigen::Vector3d r(tilt * st.random.normal(), tilt * st.random.normal(),
                              phi * st.random.normal());
      q = (centre * rotation_vector_to_quaternion(r)).normalized();
    }
    ps.place(i, q, w0);
  }
  // (6-10) compares from here: the calculated tracks restart from the KF's.
  ps.restart_calculated_tracks();
  // The tip spread the φ play leaves: a turn about tool z moves the tip by φ·|L_xy|.
  const double lever = std::hypot(station.tip_offset.x(), station.tip_offset.y());
  st.tip_spread_m2 = (phi * lever) * (phi * lever);
  st.best = 0;
  st.window_elapsed_s = 0.0;
  st.window_length_s = params.window_s;
  st.orientation_known = true;
  st.heading_anchored = true;
  st.reacquiring = false;
}

void anchor_ekf(EkfState& st, const HolderWatch& holder) {
  st.q = holder.pose().orientation;
  const double phi = holder.params().phi_sigma;
  const double tilt = holder.params().tilt_sigma;
  // δθ is in the fixed frame: the seat's tool-frame uncertainty C·D·Cᵀ.
  const Eigen::Matrix3d c = st.q.toRotationMatrix();
  const Eigen::Matrix3d d = Eigen::Vector3d(tilt * tilt, tilt * tilt, phi * phi).asDiagonal();
  st.cov.block<3, 15>(6, 0).setZero();
  st.cov.block<15, 3>(0, 6).setZero();
  st.cov.block<3, 3>(6, 6) = c * d * c.transpose();
}

} // namespace fastrack::fusion

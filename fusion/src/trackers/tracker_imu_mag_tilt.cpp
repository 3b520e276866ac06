// (4-23)..(4-26) and the choice among the four correction possibilities.
#include <fastrack/fusion/trackers/tracker_imu_mag_tilt.hpp>

#include <array>
#include <cmath>
#include <limits>

namespace fastrack::fusion {
namespace {

double sign_of(double x) {
  return x < 0.0 ? -1.0 : 1.0;
}

} // namespace

Eigen::Quaterniond correct_tilt(const Eigen::Quaterniond& q_in,
                                const Eigen::Vector3d& mean_specific_force) {
  const double norm = mean_specific_force.norm();
  if (norm <= 0.0) {
    return q_in;
  }
  const Eigen::Vector3d c = mean_specific_force / norm; // (4-18): c_xZ, c_yZ, c_zZ
  const Eigen::Quaterniond qn = q_in.normalized();
  const std::array<double, 4> q{qn.w(), qn.x(), qn.y(), qn.z()};
  const double pair03 = 0.5 * (1.0 + c.z()); // q0² + q3² (4-22)
  const double pair12 = 0.5 * (1.0 - c.z()); // q1² + q2²
  const double hx = 0.5 * c.x();             // (4-19): q1q3 − q0q2
  const double hy = 0.5 * c.y();             // (4-20): q2q3 + q0q1

  double best_error = std::numeric_limits<double>::infinity();
  std::array<double, 4> best = q;
  for (int fixed = 0; fixed < 4; ++fixed) {
    std::array<double, 4> r = q;
    if (fixed == 0 || fixed == 3) {
      // Hold q0 (4-23) and complete q3 (4-24), or the reverse.
      const int other = fixed == 0 ? 3 : 0;
      const double rest =
          pair03 - q[static_cast<std::size_t>(fixed)] * q[static_cast<std::size_t>(fixed)];
      if (rest < 0.0 || pair03 < 1e-12) {
        continue; // cannot satisfy (4-22)
      }
      r[static_cast<std::size_t>(other)] =
          sign_of(q[static_cast<std::size_t>(other)]) * std::sqrt(rest);
      // (4-25), (4-26): [q3 −q0; q0 q3]·[q1 q2]ᵀ = [hx hy]ᵀ, determinant q0² + q3².
      const double det = r[0] * r[0] + r[3] * r[3];
      r[1] = (r[3] * hx + r[0] * hy) / det;
      r[2] = (r[3] * hy - r[0] * hx) / det;
    } else {
      const int other = fixed == 1 ? 2 : 1;
      const double rest =
          pair12 - q[static_cast<std::size_t>(fixed)] * q[static_cast<std::size_t>(fixed)];
      if (rest < 0.0 || pair12 < 1e-12) {
        continue;
      }
      r[static_cast<std::size_t>(other)] =
          sign_of(q[static_cast<std::size_t>(other)]) * std::sqrt(rest);
      // [−q2 q1; q1 q2]·[q0 q3]ᵀ = [hx hy]ᵀ, determinant −(q1² + q2²).
      const double det = -(r[1] * r[1] + r[2] * r[2]);
      r[0] = (r[2] * hx - r[1] * hy) / det;
      r[3] = (-r[1] * hx - r[2] * hy) / det;
    }
    double err = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      err += (r[i] - q[i]) * (r[i] - q[i]);
    }
    if (err < best_error) {
      best_error = err;
      best = r;
    }
  }
  if (!std::isfinite(best_error)) {
    // No candidate (e.g. upside down with a degenerate pair): the smallest rotation that
    // brings the measured vertical onto +Z.
    const Eigen::Vector3d up_now = qn * c;
    return (Eigen::Quaterniond::FromTwoVectors(up_now, Eigen::Vector3d::UnitZ()) * qn).normalized();
  }
  return Eigen::Quaterniond(best[0], best[1], best[2], best[3]).normalized();
}

} // namespace fastrack::fusion

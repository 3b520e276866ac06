#include <fastrack/fusion/trackers/kfpf/magnetic_heading.hpp>

#include <cmath>

namespace fastrack::fusion {
namespace {

double dip(const Eigen::Vector3d& field) {
  return std::atan2(field.z(), std::hypot(field.x(), field.y()));
}

} // namespace

void MagneticHeading::learn(MagneticHeadingState& s) const {
  if (!params_.enabled || s.have_reference || s.learning) {
    return;
  }
  s.learning = true;
  s.sum.setZero();
  s.elapsed_s = 0.0;
}

bool MagneticHeading::undisturbed(const MagneticHeadingState& s,
                                  const Eigen::Vector3d& field) const {
  const double reference_norm = s.reference.norm();
  if (!s.have_reference || reference_norm <= 0.0) {
    return false;
  }
  return std::abs(field.norm() - reference_norm) <= params_.norm_tolerance * reference_norm &&
         std::abs(dip(field) - dip(s.reference)) <= params_.dip_tolerance_rad;
}

std::optional<double> MagneticHeading::add(MagneticHeadingState& s, const Eigen::Quaterniond& q,
                                           const Eigen::Vector3d& field, double dt) const {
  if (!params_.enabled || dt <= 0.0 || (!s.learning && !s.have_reference)) {
    return std::nullopt;
  }
  // Averaged in the fixed frame: the tool may turn within the period.
  s.sum += (q * field) * dt;
  s.elapsed_s += dt;
  if (s.learning) {
    if (s.elapsed_s >= params_.reference_time_s) {
      s.reference = s.sum / s.elapsed_s;
      s.have_reference = s.reference.head<2>().norm() > 0.0;
      s.learning = false;
      s.sum.setZero();
      s.elapsed_s = 0.0;
    }
    return std::nullopt;
  }
  if (s.elapsed_s < params_.period_s) {
    return std::nullopt;
  }
  const Eigen::Vector3d mean = s.sum / s.elapsed_s;
  s.sum.setZero();
  s.elapsed_s = 0.0;
  if (!undisturbed(s, mean)) {
    ++s.rejected;
    return std::nullopt;
  }
  ++s.accepted;
  // The turn about the vertical that takes the measured horizontal field onto the
  // reference's.
  const Eigen::Vector2d h = mean.head<2>();
  const Eigen::Vector2d r = s.reference.head<2>();
  return std::atan2(h.x() * r.y() - h.y() * r.x(), h.dot(r));
}

} // namespace fastrack::fusion

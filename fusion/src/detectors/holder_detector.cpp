// §4.4.2: the tool seated in its holder, (4-29), (4-30).
#include <fastrack/fusion/detectors/holder_detector.hpp>

#include <cmath>
#include <numbers>

namespace fastrack::fusion {

HolderDetector::HolderDetector(const HolderModel& holder, const Eigen::Vector3d& tip_offset,
                               const HolderParams& params)
    : holder_(holder)
    , tip_offset_(tip_offset)
    , params_(params) {
  holder_.orientation.normalize();
  const Eigen::Matrix3d r = holder_.orientation.toRotationMatrix();
  cos_theta_ = r(2, 2); // tool z against the vertical
  reference_accel_ = r.transpose() * Eigen::Vector3d(0, 0, params_.gravity);
}

HolderResult HolderDetector::evaluate(bool stationary, const Eigen::Vector3d& mean_accel,
                                      const Eigen::Quaterniond& current) const {
  HolderResult out;
  if (!stationary || std::abs(mean_accel.z() - params_.gravity * cos_theta_) >= params_.threshold) {
    return out;
  }
  double phi = 0.0;
  const double horizontal = std::hypot(mean_accel.x(), mean_accel.y());
  if (horizontal >= params_.min_horizontal &&
      std::hypot(reference_accel_.x(), reference_accel_.y()) >= params_.min_horizontal) {
    // (4-29): the turn about z that carries the reference x/y specific force onto the measured.
    phi = std::atan2(reference_accel_.y(), reference_accel_.x()) -
          std::atan2(mean_accel.y(), mean_accel.x());
  } else {
    // Upright holder: φ is not observable from gravity; keep the tracker's own turn.
    const Eigen::Matrix3d rel = (holder_.orientation.conjugate() * current).toRotationMatrix();
    phi = std::atan2(rel(1, 0), rel(0, 0));
  }
  phi = std::remainder(phi, 2.0 * std::numbers::pi);
  if (std::abs(phi) > params_.max_phi) {
    return out; // more turned than the holder's play allows: somewhere else at the same tilt
  }
  out.in_holder = true;
  out.phi = phi;
  out.orientation = (holder_.orientation * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()))
                        .normalized();                        // (4-30)
  out.position = holder_.tip - out.orientation * tip_offset_; // tip = P + C·L (5-1)
  return out;
}

} // namespace fastrack::fusion

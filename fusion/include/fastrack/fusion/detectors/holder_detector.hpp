// Tool in its holder (thesis §4.4.2, Rule 4-3 of the holder): the holder seats
// the tool at a known tilt θ, free only to turn a little about its own z-axis
// (φ). Stationary and |Ā_z − g·cos θ| < threshold ⇒ in the holder; then
// φ follows from the averaged x/y specific force, (4-29): with the holder's
// reference pose putting gravity in the tool's x-z plane, φ = atan(−Āy/Āx);
// in general φ = atan2(h_y, h_x) − atan2(Ā_y, Ā_x), h the specific force the
// reference pose gives. Orientation = R_holder · Rz(φ) (4-30).
#pragma once

#include <fastrack/fusion/station_model.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::fusion {

struct HolderParams {
  double gravity = 9.8036; ///< g_l, m/s²
  /// |Ā_z − g cos θ| below this, m/s² ("the maximum tilt angle measurement error";
  /// 0.2 m/s² ≈ 1.2° at the horizontal, choice).
  double threshold = 0.2;
  /// Below this horizontal specific force, m/s², φ is unobservable (tool upright): keep φ.
  double min_horizontal = 0.5;
  /// Largest |φ| the holder's play allows, rad; beyond it, not in the holder (choice: 20°).
  double max_phi = 0.35;
};

struct HolderResult {
  bool in_holder = false;
  double phi = 0.0;                                                ///< rad, about tool z
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< tool -> fixed
  Eigen::Vector3d position{0, 0, 0};                               ///< tracked point, fixed
};

class HolderDetector {
public:
  HolderDetector(const HolderModel& holder, const Eigen::Vector3d& tip_offset,
                 const HolderParams& params = {});

  /// `mean_accel`: the stationary average specific force in the tool frame, m/s².
  /// `current`: the tracker's orientation, used for φ when it is unobservable.
  HolderResult evaluate(bool stationary, const Eigen::Vector3d& mean_accel,
                        const Eigen::Quaterniond& current) const;
  double cos_theta() const { return cos_theta_; }

private:
  HolderModel holder_;
  Eigen::Vector3d tip_offset_;
  HolderParams params_;
  double cos_theta_ = 1.0;
  Eigen::Vector3d reference_accel_{0, 0, 0}; ///< h: specific force in the tool frame when seated
};

} // namespace fastrack::fusion

// Heading from the magnetometer, with disturbance rejection ([tracker]
// use_magnetometer). Where the tool only turns about the tracked point, the balancer
// sees nothing of its heading; the earth's field does, where the field is undisturbed.
//
// The field's direction in the fixed frame is not known in advance (the balancer's
// frame has no north): it is learnt, as a reference, while the heading is known
// (a known start, the holder, a bolt). After that, each period's mean field, turned
// into the fixed frame by the tracked orientation, measures the heading: the angle
// about the vertical between its horizontal part and the reference's. A period whose
// field differs from the reference in norm or in dip is a disturbance (steel, a
// motor, a magnetised tool) and is not used (VQF: D. Laidig, T. Seel, "VQF: Highly
// accurate IMU orientation estimation with bias estimation and magnetic disturbance
// rejection", Information Fusion 91, 2023: norm within 10 %, dip within 10°).
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <numbers>
#include <optional>

namespace fastrack::fusion {

struct MagneticHeadingParams {
  bool enabled = false;          ///< [tracker] use_magnetometer
  double period_s = 0.1;         ///< one measurement from this much mean field, s
  double reference_time_s = 1.0; ///< the reference is the mean over this much, s
  double norm_tolerance = 0.1; ///< |‖m‖ − ‖m_ref‖| / ‖m_ref‖ above this: disturbed (VQF)
  double dip_tolerance_rad = 10.0 * std::numbers::pi / 180.0; ///< dip off by more: disturbed (VQF)
  /// 1σ of one period's heading, rad: the field's inhomogeneity over a work cell and
  /// the calibration's residual, well above the sensor's noise (about 0.5° per sample).
  double heading_sigma_rad = 0.1;
};

/// Everything it changes (part of KfPfState).
struct MagneticHeadingState {
  bool learning = false; ///< collecting the reference
  bool have_reference = false;
  Eigen::Vector3d reference{0, 0, 0}; ///< mean field, fixed frame, gauss
  Eigen::Vector3d sum{0, 0, 0};       ///< Σ field (fixed frame) of the open period
  double elapsed_s = 0.0;             ///< length of the open period
  long accepted = 0;                  ///< periods used
  long rejected = 0;                  ///< periods taken as disturbed
};

class MagneticHeading {
public:
  explicit MagneticHeading(const MagneticHeadingParams& params = {})
      : params_(params) {}
  const MagneticHeadingParams& params() const { return params_; }

  /// The heading is known now: learn the reference over the next reference_time_s.
  /// Keeps a reference already learnt (the field of the work cell does not change).
  void learn(MagneticHeadingState& s) const;
  /// One sample: `field` in the tool frame, `q` the tracked orientation (tool →
  /// fixed). At the end of a period, the heading correction (rad, about the fixed
  /// vertical, to be applied as q ← Rz(δψ)·q) when the period was undisturbed.
  std::optional<double> add(MagneticHeadingState& s, const Eigen::Quaterniond& q,
                            const Eigen::Vector3d& field, double dt) const;
  /// Whether `field` (fixed frame) matches the reference in norm and dip.
  bool undisturbed(const MagneticHeadingState& s, const Eigen::Vector3d& field) const;

private:
  MagneticHeadingParams params_;
};

} // namespace fastrack::fusion

// Does the tracked heading agree with the balancer? A check of the accelerometer
// against the position sensor in the horizontal plane, with no noise model.
//
// The balancer's second difference over two blocks and the same combination of
// the specific force, integrated twice with the tracked orientation, measure one
// thing, the tracked point's acceleration (acceleration_pairs.hpp).
// With the heading off by δ, the horizontal part of the force's side is the
// balancer's turned by −δ about the vertical. So the angle of Σ conj(u)·w (u the
// force's horizontal vector, w the balancer's, as complex numbers) estimates δ:
// noise of either side (a motor's vibration, a vibrating phone, the balancer's
// error) adds spread, not bias, and lowers the coherence |Σ conj(u)w| / √(Σ|u|² Σ|w|²)
// instead. The check needs horizontal acceleration: without it the heading is not
// observable, and nothing is decided.
#pragma once

#include <fastrack/fusion/acceleration_pairs.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <complex>

namespace fastrack::fusion {

struct HeadingConsistencyParams {
  bool enabled = true;
  /// Length of one block, s. Long enough that a hand's acceleration (1–5 Hz) moves
  /// the tool by much more than the balancer's noise over it (0.2 s at 1 m/s²: 20 mm
  /// against 2 mm), short enough that the gravity leak of a 1° tilt error stays small.
  double block_s = 0.2;
  /// The sums forget with this time constant, s: the evidence of a few moves.
  double memory_s = 4.0;
  /// Heading error beyond which the cloud is contradicted, rad. A wrong heading that
  /// the windows and the refiner can still pull in stays below it; the lock on a
  /// wrong heading that this check exists for is tens of degrees and more.
  double max_error_rad = 1.0; // 57°
  /// Coherence needed before the angle is believed (1: the two sides agree up to the
  /// rotation; 0: no relation).
  double min_coherence = 0.5;
  /// RMS horizontal acceleration over the memory needed to judge at all, m/s².
  double min_accel_ms2 = 0.5;
  /// Floor on heading_sigma(), rad: what the coherence does not see (the balancer's
  /// point a centimetre off the IMU's, the two clocks' offset of a sample).
  double sigma_floor_rad = 0.02;
};

/// Everything the check changes (part of KfPfState).
struct HeadingConsistencyState {
  AccelerationPairsState<2> blocks; ///< horizontal components
  // The forgetting sums.
  std::complex<double> correlation{0.0, 0.0}; ///< Σ conj(u)·w, m²s²
  double force_energy = 0.0;                  ///< Σ |u|²
  double position_energy = 0.0;               ///< Σ |w|²
  double accel_energy = 0.0;                  ///< Σ |w|² over its constant-acceleration scale²
  double weight = 0.0;                        ///< Σ of the forgetting weights (pairs)
};

class HeadingConsistency {
public:
  explicit HeadingConsistency(HeadingConsistencyParams params = {})
      : params_(params) {}

  /// One IMU sample: `acceleration` is the tracked point's acceleration in the fixed
  /// frame (the force turned by the tracked orientation, less gravity), over dt.
  void add_acceleration(HeadingConsistencyState& s, const Eigen::Vector3d& acceleration, TimeNs t,
                        double dt) const;
  /// One balancer reading of the tracked point (fixed frame): closes a block when
  /// the open one has lasted block_s.
  void add_position(HeadingConsistencyState& s, const Eigen::Vector3d& position, TimeNs t) const;

  /// The estimated heading error, rad (positive: the balancer's motion is turned
  /// anticlockwise from the tracked one), when the sums carry enough to say.
  bool judged(const HeadingConsistencyState& s) const;
  double heading_error(const HeadingConsistencyState& s) const;
  double coherence(const HeadingConsistencyState& s) const;
  /// Judged, coherent, and off by more than max_error_rad with 3σ of confidence.
  bool contradicted(const HeadingConsistencyState& s) const;
  /// Judged and coherent: heading_error() is a measurement of the heading.
  bool measures(const HeadingConsistencyState& s) const;
  /// 1σ of heading_error(), rad: the phase of a coherence c over n pairs has the
  /// standard deviation √((1 − c²) / (2 n c²)) (the Cramér–Rao bound of a coherence
  /// phase estimate; Bendat & Piersol, "Random Data", 4th ed., §9.2.3).
  double heading_sigma(const HeadingConsistencyState& s) const;
  /// The tracked heading was turned by `correction` (rad, as q ← Rz·q): the sums
  /// are turned with it, so the evidence already used is not taken again as an error.
  static void turned(HeadingConsistencyState& s, double correction) {
    s.correlation *= std::polar(1.0, -correction);
  }

  /// Forget everything (a re-spread, a new anchor): the sums were of another heading.
  static void clear(HeadingConsistencyState& s) { s = HeadingConsistencyState{}; }

private:
  HeadingConsistencyParams params_;
};

} // namespace fastrack::fusion

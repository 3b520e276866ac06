// One teach-in: a tracker on the station without its bolts, fed the IMU and balancer
// samples (live from the drivers or from a recorded session), and a BoltTeacher on its
// output naming the bolts in the order given. Or, for the tip, the balancer's readings
// and the gyro's rates collected for pivot calibration (refine_pivot: the orientation
// over the pivot from the gyro, its start and bias fitted with the tip offset): from the
// moment the tool comes to rest away from the holder (the tip set in the cup) for as
// long as the tip, with the station's present tip offset, stays within pivot_radius_m
// of where it came to rest. Of several such spans the one turned furthest is fitted (a
// hold elsewhere, or the session's other moves, are not a pivot).
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/calibration/pivot_refinement.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/teach/bolt_teacher.hpp>
#include <fastrack/teach/taught_station.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::teach {

struct TeachRunParams {
  TeachParams teach;
  std::vector<std::string> ids; ///< bolts to teach, in order
  std::string tracker;          ///< empty: the station's [tracker]
  int particles = 0;            ///< 0: the station's
  bool pivot = false;           ///< collect for pivot calibration instead of bolts
  /// Pivot: the tip stays this close to where the tool came to rest; beyond, the tool is
  /// lifting out of the cup. The station's tip offset may be off by centimetres before
  /// calibration: tilted ±25°, a 20 mm error moves its tip by 17 mm (at 10 mm, seeds
  /// with a 20 mm error broke their span and were refused). What the tip does between
  /// leaving the cup and this radius is trimmed by the fit.
  double pivot_radius_m = 0.025;
  /// Pivot: the tip still within this radius for pivot_still_s is a rest (as is the
  /// tracker's own stationary test, which takes longer).
  double pivot_still_radius_m = 0.002;
  double pivot_still_s = 0.3;
  /// Pivot: a span is at most this long (s). A pivot takes seconds; a longer one is a
  /// tool lying still, and the fit's size grows with the span (a knot a second).
  double pivot_max_s = 30.0;
};

class TeachRun {
public:
  /// Throws std::invalid_argument without ids (bolt mode).
  TeachRun(const config::Station& station, TeachRunParams params);

  /// A bolt taught by this sample, if any.
  std::optional<NamedBolt> imu(const ImuSample& sample);
  void position(const PositionSample& sample);

  bool done() const { return !params_.pivot && taught_.size() == params_.ids.size(); }
  /// The id being taught now ("" when done).
  std::string next_id() const;
  double still_s() const { return teacher_.still_s(); }
  const std::vector<NamedBolt>& taught() const { return taught_; }
  const TrackState& state() const { return tracker_->state(); }
  /// Pivot mode: the fit over the span turned furthest so far.
  fusion::PivotRefinement pivot(const fusion::PivotParams& params = {}) const;

private:
  TeachRunParams params_;
  std::unique_ptr<fusion::Tracker> tracker_;
  BoltTeacher teacher_;
  Eigen::Quaterniond imu_to_tool_;
  fusion::ImuCorrection imu_correction_; ///< the tracker applies it too (make_tracker)
  std::vector<NamedBolt> taught_;
  void pivot_sample(const ImuSample& sample, const TrackState& s);
  struct PivotSpan {
    fusion::PivotMotion motion; ///< times in s from span_origin_; start: the tracker's
    double turned_rad = 0.0;    ///< the largest angle of the tracker's from its start
  };
  TimeNs span_origin_ = 0;
  std::optional<TimeNs> still_since_; ///< the tip within pivot_still_radius_m of still_anchor_
  Eigen::Vector3d still_anchor_{0, 0, 0};
  bool pivot_open_ = false;
  Eigen::Vector3d pivot_anchor_{0, 0, 0};
  PivotSpan pivot_span_; ///< the open span
  PivotSpan pivot_best_; ///< the closed span turned furthest
};

/// "B1: (x, y, z) mm ± spread, axis (…), n samples over s" and, when `reference` has
/// the bolt, how far that is from it.
std::string describe(const NamedBolt& bolt, const config::Station* reference);

} // namespace fastrack::teach

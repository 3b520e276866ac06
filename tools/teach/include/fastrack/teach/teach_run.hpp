// One teach-in: a tracker on the station without its bolts, fed the IMU and balancer
// samples (live from the drivers or from a recorded session), and a BoltTeacher on its
// output naming the bolts in the order given. Or, for the tip, the tracked point and
// orientation collected for pivot calibration.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/calibration/pivot_calibration.hpp>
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
  /// Pivot mode: the fit over every valid sample so far.
  fusion::PivotResult pivot(const fusion::PivotParams& params = {}) const;

private:
  TeachRunParams params_;
  std::unique_ptr<fusion::Tracker> tracker_;
  BoltTeacher teacher_;
  Eigen::Quaterniond imu_to_tool_;
  fusion::ImuCorrection imu_correction_; ///< the tracker applies it too (make_tracker)
  std::vector<NamedBolt> taught_;
  std::vector<Eigen::Vector3d> pivot_points_;
  std::vector<Eigen::Quaterniond> pivot_orientations_;
};

/// "B1: (x, y, z) mm ± spread, axis (…), n samples over s" and, when `reference` has
/// the bolt, how far that is from it.
std::string describe(const NamedBolt& bolt, const config::Station* reference);

} // namespace fastrack::teach

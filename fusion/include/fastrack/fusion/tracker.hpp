// One interface for every tracker (algorithms.md §5): `imu-mag`, `kf-fuzzy`,
// `kfpf`, `ekf`. The caller merges IMU and balancer samples in time order and
// feeds them in; the tracker never reads a clock or does I/O.
#pragma once

#include <fastrack/core/tool_run_event.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/types.hpp>

#include <memory>
#include <string_view>
#include <vector>

namespace fastrack::fusion {

/// How a tracker starts (`fastrack evaluate --init`).
enum class InitMode {
  Holder,  ///< from the station's holder pose
  Known,   ///< from a given orientation (e.g. the first valid truth row)
  Unknown, ///< tilt from gravity, yaw unknown
};

struct TrackerInit {
  InitMode mode = InitMode::Unknown;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< tool -> fixed, for Known
  std::optional<Eigen::Vector3d> position;                         ///< tracked point, if known
};

struct TrackerOptions {
  int particles = 20;            ///< KF-PF only
  bool use_magnetometer = false; ///< imu-mag needs it; others may ignore it
  std::uint64_t seed = 1;        ///< deterministic per seed
};

/// A bolt recognised as fastened (or re-assigned when a multi-hypothesis
/// sequence resolves later).
struct BoltEvent {
  TimeNs t = 0;
  int fastening_index = 0; ///< 0-based count of fastenings detected so far
  BoltIndex bolt = kNoBolt;
  std::vector<BoltIndex> candidates; ///< bolts that passed the gate
  bool provisional = false;          ///< may still be revised
  bool revision = false;             ///< corrects an earlier event with the same fastening_index
  double confidence = 0.0;           ///< 0..1
};

class Tracker {
public:
  virtual ~Tracker() = default;
  virtual std::string_view name() const = 0;
  virtual void reset(const TrackerInit& init) = 0;
  /// One IMU sample (IMU frame, SI units). Updates state().
  virtual void update_imu(const ImuSample& sample) = 0;
  /// One balancer position (fixed frame). Samples arrive interleaved with IMU samples by time.
  virtual void update_position(const PositionSample& sample) = 0;
  /// What the tool controller reported (in time order with the samples). Where it
  /// reports rundowns they define the fastenings: one identification per rundown
  /// (rundown_arbiter.hpp). A tracker that does not use them keeps its own detector.
  virtual void update_tool(const ToolRunEvent& /*event*/) {}
  virtual const TrackState& state() const = 0;
  /// Moves bolt events produced since the last call into `out` (appends).
  virtual void take_events(std::vector<BoltEvent>& out) = 0;
};

/// The trackers by name: "imu-mag", "kf-fuzzy", "kfpf", "ekf". Throws std::invalid_argument.
std::unique_ptr<Tracker> make_tracker(std::string_view name, const StationModel& station,
                                      const TrackerOptions& options);
std::vector<std::string_view> tracker_names();

} // namespace fastrack::fusion

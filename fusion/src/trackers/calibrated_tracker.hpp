// A tracker that sees the IMU samples through the station's calibration
// (calibration/imu_correction.hpp): what make_tracker returns for a calibrated
// station, so that stationd, evaluate, teach and replay all apply it in this one place.
#pragma once

#include <fastrack/fusion/calibration/imu_correction.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <memory>
#include <utility>

namespace fastrack::fusion {

class CalibratedTracker final : public Tracker {
public:
  CalibratedTracker(std::unique_ptr<Tracker> inner, const ImuCorrection& correction)
      : inner_(std::move(inner))
      , correction_(correction) {}

  std::string_view name() const override { return inner_->name(); }
  void reset(const TrackerInit& init) override { inner_->reset(init); }
  void update_imu(const ImuSample& sample) override {
    inner_->update_imu(correction_.apply(sample));
  }
  void update_position(const PositionSample& sample) override { inner_->update_position(sample); }
  void update_tool(const ToolRunEvent& event) override { inner_->update_tool(event); }
  const TrackState& state() const override { return inner_->state(); }
  void take_events(std::vector<BoltEvent>& out) override { inner_->take_events(out); }

private:
  std::unique_ptr<Tracker> inner_;
  ImuCorrection correction_;
};

} // namespace fastrack::fusion

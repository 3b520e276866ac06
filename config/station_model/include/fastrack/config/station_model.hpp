// The bridge from the station file to the estimators: fusion reads no files,
// so stationd and the tools build its StationModel from a loaded Station.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <memory>
#include <string>

namespace fastrack::config {

/// Geometry, IMU mounting, balancer accuracy, holder, bolts and sequence of
/// `station` in fusion's types. Quaternions and axes are normalised (the
/// loader has checked them to 1e-6); a cylinder tolerance gives its radius.
fusion::StationModel to_station_model(const Station& station);
/// The station's [calibration] as the correction every sample goes through (the
/// model's imu_correction; the teachers take their specific force through it too).
fusion::ImuCorrection to_imu_correction(const Station& station);
/// The station's tracker: `name` (empty: [tracker] name) with `particles` (0: the
/// station's), its seed and magnetometer use, on to_station_model(station), reset to
/// start from the holder where the station has one (thesis §4.4.2; the tracker checks
/// the tool is there), else from an unknown orientation.
std::unique_ptr<fusion::Tracker>
make_station_tracker(const Station& station, const std::string& name = {}, int particles = 0);

} // namespace fastrack::config

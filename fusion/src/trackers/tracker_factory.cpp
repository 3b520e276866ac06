// make_tracker (tracker.hpp): the trackers by name. fusion-A's two trackers are
// linked in when their headers exist.
#include "calibrated_tracker.hpp"

#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>
#include <fastrack/fusion/trackers/tracker_ekf.hpp>

#if __has_include(<fastrack/fusion/trackers/tracker_imu_mag.hpp>)
#include <fastrack/fusion/trackers/tracker_imu_mag.hpp>
#define FASTRACK_HAVE_IMU_MAG 1
#endif
#if __has_include(<fastrack/fusion/trackers/tracker_kf_fuzzy.hpp>)
#include <fastrack/fusion/trackers/tracker_kf_fuzzy.hpp>
#define FASTRACK_HAVE_KF_FUZZY 1
#endif

#include <stdexcept>
#include <string>

namespace fastrack::fusion {

namespace {

std::unique_ptr<Tracker> make_uncalibrated(std::string_view name, const StationModel& station,
                                           const TrackerOptions& options) {
  if (name == "kfpf") {
    if (options.particles < 1) {
      throw std::invalid_argument("kfpf: --particles must be at least 1, got " +
                                  std::to_string(options.particles));
    }
    KfPfParams params = kfpf_params_for(options.particles);
    params.magnetometer.enabled = options.use_magnetometer;
    return std::make_unique<KfPf>(station, params, options.seed);
  }
  if (name == "ekf") {
    return std::make_unique<Ekf>(station, EkfParams{});
  }
#ifdef FASTRACK_HAVE_IMU_MAG
  if (name == "imu-mag") {
    return make_imu_mag_tracker(station, options);
  }
#endif
#ifdef FASTRACK_HAVE_KF_FUZZY
  if (name == "kf-fuzzy") {
    return make_kf_fuzzy_tracker(station, options);
  }
#endif
  std::string known;
  for (auto n : tracker_names()) {
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("unknown tracker '" + std::string(name) + "' (available: " + known +
                              ")");
}

} // namespace

std::unique_ptr<Tracker> make_tracker(std::string_view name, const StationModel& station,
                                      const TrackerOptions& options) {
  auto tracker = make_uncalibrated(name, station, options);
  if (station.imu_correction.is_identity()) {
    return tracker; // an uncalibrated station: the samples as read, at no cost
  }
  return std::make_unique<CalibratedTracker>(std::move(tracker), station.imu_correction);
}

std::vector<std::string_view> tracker_names() {
  std::vector<std::string_view> names;
#ifdef FASTRACK_HAVE_IMU_MAG
  names.emplace_back("imu-mag");
#endif
#ifdef FASTRACK_HAVE_KF_FUZZY
  names.emplace_back("kf-fuzzy");
#endif
  names.emplace_back("kfpf");
  names.emplace_back("ekf");
  return names;
}

} // namespace fastrack::fusion

#include <fastrack/config/station_model.hpp>
#include <fastrack/teach/teach_run.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace fastrack::teach {

namespace {

std::optional<Eigen::Vector3d> holder_tip(const config::Station& station) {
  if (!station.tool.holder) {
    return std::nullopt;
  }
  const auto& t = station.tool.holder->tip;
  return Eigen::Vector3d(t[0], t[1], t[2]);
}

TeachParams with_gravity(TeachParams p, const config::Station& station) {
  p.gravity = station.gravity;
  return p;
}

} // namespace

TeachRun::TeachRun(const config::Station& station, TeachRunParams params)
    : params_(std::move(params))
    , teacher_(with_gravity(params_.teach, station), holder_tip(station))
    , imu_to_tool_(config::to_station_model(station).imu_to_tool)
    , imu_correction_(config::to_imu_correction(station)) {
  if (!params_.pivot && params_.ids.empty()) {
    throw std::invalid_argument("teach: no bolt ids to teach");
  }
  // Teaching starts with the tool in its holder; the tracker knows no bolts (it would
  // pull a hold towards the station's old positions: teach_tracker()).
  tracker_ = teach_tracker(station, params_.tracker, params_.particles);
}

std::optional<NamedBolt> TeachRun::imu(const ImuSample& sample) {
  tracker_->update_imu(sample);
  const TrackState& s = tracker_->state();
  if (params_.pivot) {
    pivot_sample(sample, s);
    return std::nullopt;
  }
  if (done()) {
    return std::nullopt;
  }
  if (auto taught =
          teacher_.update(s, imu_to_tool_ * imu_correction_.accel(to_eigen(sample.accel)))) {
    taught_.push_back(NamedBolt{next_id(), *taught});
    return taught_.back();
  }
  return std::nullopt;
}

void TeachRun::position(const PositionSample& sample) {
  if (sample.valid) {
    tracker_->update_position(sample);
    teacher_.balancer(to_eigen(sample.p), sample.t);
    if (pivot_open_ && sample.t >= span_origin_) {
      pivot_span_.motion.point_t.push_back(1e-9 * static_cast<double>(sample.t - span_origin_));
      pivot_span_.motion.points.push_back(to_eigen(sample.p));
    }
  }
}

std::string TeachRun::next_id() const {
  return done() || params_.pivot ? std::string() : params_.ids[taught_.size()];
}

void TeachRun::pivot_sample(const ImuSample& sample, const TrackState& s) {
  const auto close = [this] {
    if (pivot_span_.turned_rad > pivot_best_.turned_rad) {
      pivot_best_ = std::move(pivot_span_);
    }
    pivot_span_ = PivotSpan{};
    pivot_open_ = false;
  };
  if (!s.valid || s.in_holder) {
    close();
    return;
  }
  const Eigen::Quaterniond q = to_eigen(s.orientation);
  // At rest: the tracker says so, or the tip has stayed put for pivot_still_s (a short
  // rest in the cup before the turning starts is shorter than the tracker's own test).
  if (!still_since_ || (to_eigen(s.tip) - still_anchor_).norm() > params_.pivot_still_radius_m) {
    still_anchor_ = to_eigen(s.tip);
    still_since_ = s.t;
  }
  const bool at_rest =
      s.stationary || 1e-9 * static_cast<double>(s.t - *still_since_) >= params_.pivot_still_s;
  if (!pivot_open_) {
    if (!at_rest) {
      return; // the tool comes to rest with its tip in the cup first
    }
    pivot_open_ = true;
    pivot_anchor_ = to_eigen(s.tip);
    span_origin_ = sample.t;
    pivot_span_.motion.start = q;
  }
  if ((to_eigen(s.tip) - pivot_anchor_).norm() > params_.pivot_radius_m) {
    close(); // the tip left the cup
    return;
  }
  if (1e-9 * static_cast<double>(sample.t - span_origin_) > params_.pivot_max_s) {
    close(); // a tool left lying still, not a pivot: the span starts again
    return;
  }
  // The rate in the tool frame, calibrated as the tracker has it.
  pivot_span_.motion.rate_t.push_back(1e-9 * static_cast<double>(sample.t - span_origin_));
  pivot_span_.motion.rates.push_back(imu_to_tool_ * imu_correction_.gyro(to_eigen(sample.gyro)));
  pivot_span_.turned_rad =
      std::max(pivot_span_.turned_rad, pivot_span_.motion.start.angularDistance(q));
}

fusion::PivotRefinement TeachRun::pivot(const fusion::PivotParams& params) const {
  const PivotSpan& span =
      pivot_span_.turned_rad > pivot_best_.turned_rad ? pivot_span_ : pivot_best_;
  return fusion::refine_pivot(span.motion, params);
}

std::string describe(const NamedBolt& bolt, const config::Station* reference) {
  const TaughtBolt& t = bolt.taught;
  char text[320];
  std::snprintf(text, sizeof text,
                "%s: (%.1f, %.1f, %.1f) mm, spread %.2f mm; axis (%.3f, %.3f, %.3f), spread "
                "%.2f°; %d samples over %.2f s",
                bolt.id.c_str(), t.position.x() * 1e3, t.position.y() * 1e3, t.position.z() * 1e3,
                t.spread_m * 1e3, t.axis.x(), t.axis.y(), t.axis.z(), t.axis_spread_deg, t.samples,
                t.window_s);
  std::string out = text;
  if (t.tilt_from_accelerometer) {
    std::snprintf(text, sizeof text, "; tilt from the accelerometer (%.2f° from the tracker's)",
                  t.tilt_correction_deg);
    out += text;
  } else {
    out += "; tilt the tracker's (no rest in the holder yet)";
  }
  if (t.heading_from_balancer) {
    std::snprintf(text, sizeof text,
                  "; heading from the balancer (%.2f° ± %.2f° from the tracker's)",
                  t.heading_correction_deg, t.heading_sigma_deg);
    out += text;
  } else {
    out += "; heading the tracker's (the move to it did not measure it)";
  }
  const int i = reference != nullptr ? reference->bolt_index(bolt.id) : -1;
  if (i >= 0) {
    const config::Bolt& b = reference->bolts[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p(b.position[0], b.position[1], b.position[2]);
    const Eigen::Vector3d a = Eigen::Vector3d(b.axis[0], b.axis[1], b.axis[2]).normalized();
    const double angle =
        std::acos(std::clamp(a.dot(t.axis.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    std::snprintf(text, sizeof text, "; %.1f mm and %.2f° from the file's %s",
                  (t.position - p).norm() * 1e3, angle, bolt.id.c_str());
    out += text;
  }
  return out;
}

} // namespace fastrack::teach

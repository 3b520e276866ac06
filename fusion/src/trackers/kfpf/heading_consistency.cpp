#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

// Pairs of blocks needed before the sums say anything (three moves' worth of blocks
// is under a second; the memory then decides).
constexpr double kMinPairs = 3.0;
// A block this many times block_s long spans a gap in the readings (the optical
// marker lost, a dropped SYNC): the Taylor pair across it is not comparable.
constexpr double kMaxBlockFactor = 3.0;
// The confidence a contradiction needs, in the estimate's σ (heading_sigma()).
constexpr double kContradictionSigmas = 3.0;

Eigen::Vector2d horizontal(const Eigen::Vector3d& v) {
  return {v.x(), v.y()};
}

} // namespace

void HeadingConsistency::add_acceleration(HeadingConsistencyState& s,
                                          const Eigen::Vector3d& acceleration, TimeNs t,
                                          double dt) const {
  if (!params_.enabled || !s.block_open || dt <= 0.0) {
    return;
  }
  // The sample covers (t − dt, t]: its moment at the interval's middle.
  const double since = seconds(t - s.block_start) - 0.5 * dt;
  const Eigen::Vector2d a = horizontal(acceleration) * dt;
  s.force_sum += a;
  s.force_moment += a * since;
}

void HeadingConsistency::add_position(HeadingConsistencyState& s, const Eigen::Vector3d& position,
                                      TimeNs t) const {
  if (!params_.enabled) {
    return;
  }
  const Eigen::Vector2d p = horizontal(position);
  const auto open_block = [&](bool keep_previous) {
    s.block_open = true;
    s.block_start = t;
    s.force_sum.setZero();
    s.force_moment.setZero();
    s.have_previous = keep_previous;
    s.position_mid = p;
  };
  if (!s.block_open) {
    open_block(false);
    return;
  }
  const double length = seconds(t - s.block_start);
  if (length < params_.block_s) {
    return;
  }
  if (length > kMaxBlockFactor * params_.block_s) {
    open_block(false);
    return;
  }
  if (s.have_previous) {
    const double t1 = s.previous_length_s;
    const double t2 = length;
    // The two sides of the Taylor identity in the header.
    const Eigen::Vector2d u = t1 * (t2 * s.force_sum - s.force_moment) + t2 * s.previous_moment;
    const Eigen::Vector2d w = t1 * (p - s.position_mid) - t2 * (s.position_mid - s.position_start);
    const std::complex<double> uc(u.x(), u.y());
    const std::complex<double> wc(w.x(), w.y());
    const double keep = std::exp(-t2 / params_.memory_s);
    // For a constant acceleration a both sides are a·t1·t2·(t1 + t2)/2.
    const double scale = 0.5 * t1 * t2 * (t1 + t2);
    s.correlation = keep * s.correlation + std::conj(uc) * wc;
    s.force_energy = keep * s.force_energy + std::norm(uc);
    s.position_energy = keep * s.position_energy + std::norm(wc);
    s.accel_energy = keep * s.accel_energy + std::norm(wc) / (scale * scale);
    s.weight = keep * s.weight + 1.0;
  }
  s.previous_length_s = length;
  s.previous_moment = s.force_moment;
  s.position_start = s.position_mid;
  open_block(true);
}

bool HeadingConsistency::judged(const HeadingConsistencyState& s) const {
  if (!params_.enabled || s.weight < kMinPairs) {
    return false;
  }
  return s.accel_energy / s.weight >= params_.min_accel_ms2 * params_.min_accel_ms2;
}

double HeadingConsistency::heading_error(const HeadingConsistencyState& s) const {
  return std::arg(s.correlation);
}

double HeadingConsistency::coherence(const HeadingConsistencyState& s) const {
  const double energy = s.force_energy * s.position_energy;
  return energy > 0.0 ? std::abs(s.correlation) / std::sqrt(energy) : 0.0;
}

bool HeadingConsistency::measures(const HeadingConsistencyState& s) const {
  return judged(s) && coherence(s) >= params_.min_coherence;
}

double HeadingConsistency::heading_sigma(const HeadingConsistencyState& s) const {
  const double c = std::min(coherence(s), 1.0 - 1e-9);
  if (c <= 0.0 || s.weight <= 0.0) {
    return std::numbers::pi;
  }
  return std::max(params_.sigma_floor_rad, std::sqrt((1.0 - c * c) / (2.0 * s.weight * c * c)));
}

bool HeadingConsistency::contradicted(const HeadingConsistencyState& s) const {
  // Off by more than the bound with confidence: the bound lies below the estimate's
  // lower 3σ limit (a coherence just above its minimum over a dozen blocks has a σ of
  // about 16°: one such window once turned a right heading by 63° on the tilted faces).
  return measures(s) && std::abs(heading_error(s)) - kContradictionSigmas * heading_sigma(s) >
                            params_.max_error_rad;
}

} // namespace fastrack::fusion

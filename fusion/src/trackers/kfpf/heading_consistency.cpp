#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

// Pairs of blocks needed before the sums say anything (three moves' worth of blocks
// is under a second; the memory then decides).
constexpr double kMinPairs = 3.0;
// The confidence a contradiction needs, in the estimate's σ (heading_sigma()).
constexpr double kContradictionSigmas = 3.0;

Eigen::Vector2d horizontal(const Eigen::Vector3d& v) {
  return {v.x(), v.y()};
}

} // namespace

void HeadingConsistency::add_acceleration(HeadingConsistencyState& s,
                                          const Eigen::Vector3d& acceleration, TimeNs t,
                                          double dt) const {
  if (params_.enabled) {
    add_pair_acceleration(s.blocks, horizontal(acceleration), t, dt);
  }
}

void HeadingConsistency::add_position(HeadingConsistencyState& s, const Eigen::Vector3d& position,
                                      TimeNs t) const {
  if (!params_.enabled) {
    return;
  }
  const auto pair = add_pair_position(s.blocks, horizontal(position), t, params_.block_s);
  if (!pair) {
    return;
  }
  const std::complex<double> uc(pair->acceleration_side.x(), pair->acceleration_side.y());
  const std::complex<double> wc(pair->position_side.x(), pair->position_side.y());
  const double keep = std::exp(-pair->t2 / params_.memory_s);
  const double scale = pair->scale();
  s.correlation = keep * s.correlation + std::conj(uc) * wc;
  s.force_energy = keep * s.force_energy + std::norm(uc);
  s.position_energy = keep * s.position_energy + std::norm(wc);
  s.accel_energy = keep * s.accel_energy + std::norm(wc) / (scale * scale);
  s.weight = keep * s.weight + 1.0;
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

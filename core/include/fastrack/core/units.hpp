// Angle units, named by what they convert, so that no constant means the opposite
// in another file: angle_rad = angle_deg * kRadPerDeg, angle_deg = angle_rad * kDegPerRad.
#pragma once

#include <numbers>

namespace fastrack {

inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

} // namespace fastrack

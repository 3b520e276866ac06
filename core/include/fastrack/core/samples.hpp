// The sensor samples the drivers hand to the tracker (architecture.md, "Data
// types at the seams"), already in SI units.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/core/vec3.hpp>

#include <cstdint>

namespace fastrack {

/// One inertial sample, in the IMU's own frame.
struct ImuSample {
  TimeNs t = 0;                   ///< when it was taken (device time, mapped to the host clock)
  TimeNs arrival = 0;             ///< when the host received the bytes
  Vec3 accel;                     ///< specific force, m/s²
  Vec3 gyro;                      ///< angular rate, rad/s
  Vec3 mag;                       ///< magnetic field, gauss
  bool has_mag = false;           ///< false for 0xC2 packets or NaN fields
  std::uint64_t device_ticks = 0; ///< unwrapped 3DM-GX2 timer (19,660,800 ticks/s)
  std::uint64_t seq = 0;          ///< running sample number since the stream started
};

/// One balancer position: the tracked point (the tool's centre of mass).
struct PositionSample {
  TimeNs t = 0;                 ///< time of the SYNC the three TPDO2 answered
  Vec3 p;                       ///< tracked point, fixed frame, m
  std::uint32_t raw_length = 0; ///< encoder value, µm
  std::uint32_t raw_alpha = 0;  ///< encoder counts
  std::uint32_t raw_beta = 0;   ///< encoder counts
  bool valid = true;
};

} // namespace fastrack

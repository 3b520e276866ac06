// A session's imu.log as the virtual 3DM-GX2 plays it: the rx byte stream re-chunked
// per packet, each packet due at the time of the chunk that completed it.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/protocol/gx2.hpp>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fastrack::replay {

struct RecordedPacket {
  TimeNs t = 0;                    ///< arrival in the log (session clock)
  std::vector<std::uint8_t> bytes; ///< the reply exactly as recorded
  gx2::Gx2Sample sample;           ///< decoded (for polled replies and C2/C1 conversion)
};

struct RecordedImu {
  std::vector<RecordedPacket> packets;   ///< inertial replies (0xC2 / 0xCB), in log order
  gx2::Gx2StreamParser::Counters parser; ///< what splitting the log found
};

/// Reads imu.log (rx chunks only; tx chunks are the recording host's and are skipped).
/// Throws session::SessionError naming file and line on a malformed line.
RecordedImu load_recorded_imu(const std::filesystem::path& imu_log);

} // namespace fastrack::replay

// A classic CAN 2.0 frame, independent of the transport, and its conversion to and from
// Linux's `struct can_frame` (<linux/can.h>: 16 bytes; can_id carries CAN_EFF_FLAG,
// CAN_RTR_FLAG and CAN_ERR_FLAG in its top three bits).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

struct can_frame; // <linux/can.h>

namespace fastrack::protocol {

struct CanFrame {
  std::uint32_t id = 0;  ///< 11-bit, 29-bit (extended), or the error class (error frames)
  bool extended = false; ///< 29-bit identifier
  bool rtr = false;      ///< remote transmission request (no data)
  bool error = false;    ///< error frame (id = error class bits, CAN_ERR_MASK)
  std::uint8_t dlc = 0;  ///< 0..8
  std::array<std::uint8_t, 8> data{};

  /// Equal when id, flags and dlc match and the first dlc data bytes match (for RTR
  /// frames no data is compared: they carry none).
  friend bool operator==(const CanFrame& a, const CanFrame& b);
};

inline constexpr std::size_t kLinuxCanFrameSize = 16;

/// Fills a Linux can_frame (all 16 bytes, unused data zeroed).
void to_linux(const CanFrame& frame, ::can_frame& out);
/// From a Linux can_frame; a len above 8 is clamped to 8 (Linux does the same for CAN 2.0).
CanFrame from_linux(const ::can_frame& in);

/// The same through the 16 raw bytes of a struct can_frame in host byte order, as read
/// from or written to a PF_CAN raw socket or the unix: SOCK_SEQPACKET endpoint.
std::array<std::uint8_t, kLinuxCanFrameSize> to_linux_bytes(const CanFrame& frame);
CanFrame from_linux_bytes(const std::array<std::uint8_t, kLinuxCanFrameSize>& bytes);

} // namespace fastrack::protocol

// CanFrame <-> Linux struct can_frame (<linux/can.h>).
#include <fastrack/protocol/can_frame.hpp>

#include <algorithm>
#include <cstring>
#include <linux/can.h>

namespace fastrack::protocol {

static_assert(sizeof(::can_frame) == kLinuxCanFrameSize, "struct can_frame is 16 bytes");

bool operator==(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.extended != b.extended || a.rtr != b.rtr || a.error != b.error ||
      a.dlc != b.dlc) {
    return false;
  }
  if (a.rtr) {
    return true;
  }
  const std::size_t n = std::min<std::size_t>(a.dlc, 8);
  return std::equal(a.data.begin(), a.data.begin() + static_cast<std::ptrdiff_t>(n),
                    b.data.begin());
}

void to_linux(const CanFrame& frame, ::can_frame& out) {
  std::memset(&out, 0, sizeof out);
  canid_t id = 0;
  if (frame.error) {
    id = (frame.id & CAN_ERR_MASK) | CAN_ERR_FLAG;
  } else if (frame.extended) {
    id = (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  } else {
    id = frame.id & CAN_SFF_MASK;
  }
  if (frame.rtr) {
    id |= CAN_RTR_FLAG;
  }
  out.can_id = id;
  out.can_dlc = std::min<std::uint8_t>(frame.dlc, CAN_MAX_DLEN);
  if (!frame.rtr) {
    std::memcpy(out.data, frame.data.data(), out.can_dlc);
  }
}

CanFrame from_linux(const ::can_frame& in) {
  CanFrame f;
  f.error = (in.can_id & CAN_ERR_FLAG) != 0;
  f.extended = !f.error && (in.can_id & CAN_EFF_FLAG) != 0;
  f.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
  if (f.error) {
    f.id = in.can_id & CAN_ERR_MASK;
  } else if (f.extended) {
    f.id = in.can_id & CAN_EFF_MASK;
  } else {
    f.id = in.can_id & CAN_SFF_MASK;
  }
  f.dlc = std::min<std::uint8_t>(in.can_dlc, CAN_MAX_DLEN);
  if (!f.rtr) {
    std::memcpy(f.data.data(), in.data, f.dlc);
  }
  return f;
}

std::array<std::uint8_t, kLinuxCanFrameSize> to_linux_bytes(const CanFrame& frame) {
  ::can_frame raw{};
  to_linux(frame, raw);
  std::array<std::uint8_t, kLinuxCanFrameSize> bytes{};
  std::memcpy(bytes.data(), &raw, sizeof raw);
  return bytes;
}

CanFrame from_linux_bytes(const std::array<std::uint8_t, kLinuxCanFrameSize>& bytes) {
  ::can_frame raw{};
  std::memcpy(&raw, bytes.data(), sizeof raw);
  return from_linux(raw);
}

} // namespace fastrack::protocol

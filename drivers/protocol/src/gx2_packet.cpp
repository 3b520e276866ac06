// 3DM-GX2 packet layouts: wire.md §1 table (offsets are 0-based byte positions).
#include <fastrack/protocol/gx2_packet.hpp>

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fastrack::gx2 {

std::size_t reply_length(std::uint8_t command) {
  switch (command) {
  case RawCounts:
  case AccelRate:
    return 31;
  case AccelRateMag:
    return 43;
  case ContinuousMode:
    return 8;
  case CaptureGyroBias:
    return 19;
  case FirmwareVersion:
    return 7;
  case DeviceIdentifier:
    return 20;
  default:
    return 0; // 0xFA has no reply; anything else is unknown
  }
}

std::size_t request_length(std::uint8_t command) {
  switch (command) {
  case ContinuousMode:
    return 4;
  case CaptureGyroBias:
    return 5;
  case DeviceIdentifier:
    return 2;
  case RawCounts:
  case AccelRate:
  case AccelRateMag:
  case StopContinuous:
  case FirmwareVersion:
    return 1;
  default:
    return 0;
  }
}

std::uint16_t checksum(std::span<const std::uint8_t> bytes) {
  unsigned sum = 0;
  for (const std::uint8_t b : bytes) {
    sum += b;
  }
  return static_cast<std::uint16_t>(sum & 0xFFFFU);
}

bool checksum_ok(std::span<const std::uint8_t> reply) {
  if (reply.empty() || reply.size() != reply_length(reply[0])) {
    return false;
  }
  const std::size_t n = reply.size() - 2;
  const auto wanted = static_cast<std::uint16_t>((unsigned{reply[n]} << 8U) | reply[n + 1]);
  return checksum(reply.first(n)) == wanted;
}

std::int64_t wire_time_ns(std::size_t bytes, int baud) {
  if (baud <= 0) {
    throw std::invalid_argument("wire_time_ns: baud must be positive");
  }
  // 8N1: start bit, 8 data bits, stop bit.
  return static_cast<std::int64_t>(bytes) * 10 * 1'000'000'000 / baud;
}

std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return (std::uint32_t{bytes[offset]} << 24U) | (std::uint32_t{bytes[offset + 1]} << 16U) |
         (std::uint32_t{bytes[offset + 2]} << 8U) | std::uint32_t{bytes[offset + 3]};
}

float read_f32(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return std::bit_cast<float>(read_u32(bytes, offset));
}

void write_u32(std::span<std::uint8_t> bytes, std::size_t offset, std::uint32_t value) {
  bytes[offset] = static_cast<std::uint8_t>(value >> 24U);
  bytes[offset + 1] = static_cast<std::uint8_t>(value >> 16U);
  bytes[offset + 2] = static_cast<std::uint8_t>(value >> 8U);
  bytes[offset + 3] = static_cast<std::uint8_t>(value);
}

void write_f32(std::span<std::uint8_t> bytes, std::size_t offset, float value) {
  write_u32(bytes, offset, std::bit_cast<std::uint32_t>(value));
}

namespace {

template <std::size_t N>
void seal(std::array<std::uint8_t, N>& packet) {
  const std::uint16_t sum = checksum(std::span<const std::uint8_t>(packet.data(), N - 2));
  packet[N - 2] = static_cast<std::uint8_t>(sum >> 8U);
  packet[N - 1] = static_cast<std::uint8_t>(sum & 0xFFU);
}

void write_vec(std::span<std::uint8_t> bytes, std::size_t offset, const std::array<float, 3>& v) {
  for (std::size_t i = 0; i < 3; ++i) {
    write_f32(bytes, offset + 4 * i, v[i]);
  }
}

std::array<float, 3> read_vec(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return {read_f32(bytes, offset), read_f32(bytes, offset + 4), read_f32(bytes, offset + 8)};
}

bool is_reply(std::span<const std::uint8_t> reply, std::uint8_t command) {
  return !reply.empty() && reply[0] == command && checksum_ok(reply);
}

} // namespace

CbPacket encode_cb(const Gx2Sample& sample) {
  CbPacket p{};
  p[0] = AccelRateMag;
  write_vec(p, 1, sample.accel_g);
  write_vec(p, 13, sample.rate_rads);
  write_vec(p, 25, sample.mag_gauss);
  write_u32(p, 37, sample.timer);
  seal(p);
  return p;
}

C2Packet encode_c2(const Gx2Sample& sample) {
  C2Packet p{};
  p[0] = AccelRate;
  write_vec(p, 1, sample.accel_g);
  write_vec(p, 13, sample.rate_rads);
  write_u32(p, 25, sample.timer);
  seal(p);
  return p;
}

C1Packet encode_c1(const Gx2RawCounts& counts) {
  C1Packet p{};
  p[0] = RawCounts;
  write_vec(p, 1, counts.accel);
  write_vec(p, 13, counts.rate);
  write_u32(p, 25, counts.timer);
  seal(p);
  return p;
}

C4Packet encode_continuous_echo(std::uint8_t cc, std::uint32_t timer) {
  C4Packet p{};
  p[0] = ContinuousMode;
  p[1] = cc;
  write_u32(p, 2, timer);
  seal(p);
  return p;
}

CdPacket encode_gyro_bias(const std::array<float, 3>& bias_rads, std::uint32_t timer) {
  CdPacket p{};
  p[0] = CaptureGyroBias;
  write_vec(p, 1, bias_rads);
  write_u32(p, 13, timer);
  seal(p);
  return p;
}

E9Packet encode_firmware_version(std::uint32_t version) {
  E9Packet p{};
  p[0] = FirmwareVersion;
  write_u32(p, 1, version);
  seal(p);
  return p;
}

EaPacket encode_device_identifier(std::uint8_t selector, std::string_view text) {
  if (text.size() > 16) {
    throw std::invalid_argument("encode_device_identifier: text longer than 16 characters");
  }
  EaPacket p{};
  p[0] = DeviceIdentifier;
  p[1] = selector;
  for (std::size_t i = 0; i < 16; ++i) {
    p[2 + i] = i < text.size() ? static_cast<std::uint8_t>(text[i]) : std::uint8_t{' '};
  }
  seal(p);
  return p;
}

std::array<std::uint8_t, 4> encode_continuous_request(std::uint8_t cc) {
  return {ContinuousMode, kConfirm1, kConfirm2, cc};
}

std::array<std::uint8_t, 5> encode_gyro_bias_request(std::uint16_t ms) {
  return {CaptureGyroBias, kConfirm1, kConfirm2, static_cast<std::uint8_t>(ms >> 8U),
          static_cast<std::uint8_t>(ms & 0xFFU)};
}

std::array<std::uint8_t, 2> encode_device_identifier_request(std::uint8_t selector) {
  return {DeviceIdentifier, selector};
}

std::optional<Gx2Sample> decode_sample(std::span<const std::uint8_t> reply) {
  Gx2Sample s;
  if (is_reply(reply, AccelRateMag)) {
    s.command = AccelRateMag;
    s.accel_g = read_vec(reply, 1);
    s.rate_rads = read_vec(reply, 13);
    s.mag_gauss = read_vec(reply, 25);
    s.timer = read_u32(reply, 37);
    return s;
  }
  if (is_reply(reply, AccelRate)) {
    s.command = AccelRate;
    s.accel_g = read_vec(reply, 1);
    s.rate_rads = read_vec(reply, 13);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    s.mag_gauss = {nan, nan, nan};
    s.timer = read_u32(reply, 25);
    return s;
  }
  return std::nullopt;
}

std::optional<Gx2RawCounts> decode_c1(std::span<const std::uint8_t> reply) {
  if (!is_reply(reply, RawCounts)) {
    return std::nullopt;
  }
  return Gx2RawCounts{read_vec(reply, 1), read_vec(reply, 13), read_u32(reply, 25)};
}

std::optional<Gx2ContinuousEcho> decode_continuous_echo(std::span<const std::uint8_t> reply) {
  if (!is_reply(reply, ContinuousMode)) {
    return std::nullopt;
  }
  return Gx2ContinuousEcho{reply[1], read_u32(reply, 2)};
}

std::optional<Gx2GyroBias> decode_gyro_bias(std::span<const std::uint8_t> reply) {
  if (!is_reply(reply, CaptureGyroBias)) {
    return std::nullopt;
  }
  return Gx2GyroBias{read_vec(reply, 1), read_u32(reply, 13)};
}

std::optional<std::uint32_t> decode_firmware_version(std::span<const std::uint8_t> reply) {
  if (!is_reply(reply, FirmwareVersion)) {
    return std::nullopt;
  }
  return read_u32(reply, 1);
}

std::optional<Gx2DeviceIdentifier> decode_device_identifier(std::span<const std::uint8_t> reply) {
  if (!is_reply(reply, DeviceIdentifier)) {
    return std::nullopt;
  }
  Gx2DeviceIdentifier id;
  id.selector = reply[1];
  id.text.assign(reply.begin() + 2, reply.begin() + 18);
  return id;
}

} // namespace fastrack::gx2

// MicroStrain 3DM-GX2 packets (wire.md §1; MicroStrain "3DM-GX2 Data Communications
// Protocol" v1.19): command bytes, reply lengths, checksum, encoders and decoders.
// Big-endian, IEEE-754 binary32 floats, every reply ends with a uint16 checksum
// (sum of all preceding bytes mod 65536, MSB first). Pure: no I/O.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace fastrack::gx2 {

inline constexpr std::uint32_t kTicksPerSecond = 19'660'800; ///< timer rate (wire.md §1)
inline constexpr double kMetresPerSecond2PerG = 9.80665;     ///< standard gravity, g -> m/s²

/// Command bytes (host -> device) and the header byte of their replies.
enum Command : std::uint8_t {
  RawCounts = 0xC1,
  AccelRate = 0xC2,
  AccelRateMag = 0xCB,
  ContinuousMode = 0xC4,
  StopContinuous = 0xFA,
  CaptureGyroBias = 0xCD,
  FirmwareVersion = 0xE9,
  DeviceIdentifier = 0xEA,
};

/// The two confirmation bytes that follow C4 and CD in a request.
inline constexpr std::uint8_t kConfirm1 = 0xC1;
inline constexpr std::uint8_t kConfirm2 = 0x29;

inline constexpr std::size_t kMaxReplyLength = 43; ///< 0xCB

/// Length in bytes of the device's reply to `command`, checksum included;
/// 0 when the command has no reply (0xFA) or is unknown.
std::size_t reply_length(std::uint8_t command);

/// Length of the host's request starting with `command` (C4: `C4 C1 29 cc` = 4,
/// CD: `CD C1 29 tH tL` = 5, EA: `EA s` = 2, the other known commands 1);
/// 0 for a byte that starts no known request.
std::size_t request_length(std::uint8_t command);

/// Sum of the bytes, mod 65536.
std::uint16_t checksum(std::span<const std::uint8_t> bytes);

/// True when `reply` has the length its header byte implies and its checksum matches.
bool checksum_ok(std::span<const std::uint8_t> reply);

/// Time to transmit `bytes` at `baud` in 8N1 (10 bits per byte), in ns.
std::int64_t wire_time_ns(std::size_t bytes, int baud);

/// One inertial reply (0xC2 or 0xCB) in the device's units.
struct Gx2Sample {
  std::uint8_t command = AccelRateMag;
  std::array<float, 3> accel_g{0.0F, 0.0F, 0.0F};
  std::array<float, 3> rate_rads{0.0F, 0.0F, 0.0F};
  std::array<float, 3> mag_gauss{0.0F, 0.0F, 0.0F}; ///< NaN for 0xC2
  std::uint32_t timer = 0;
};

/// 0xC1: six raw A/D values (0–65535 ↔ 0–5 V), sent as floats.
struct Gx2RawCounts {
  std::array<float, 3> accel{0.0F, 0.0F, 0.0F};
  std::array<float, 3> rate{0.0F, 0.0F, 0.0F};
  std::uint32_t timer = 0;
};

/// 0xC4 reply: the packet now streamed (0 = stopped).
struct Gx2ContinuousEcho {
  std::uint8_t command = 0;
  std::uint32_t timer = 0;
};

/// 0xCD reply.
struct Gx2GyroBias {
  std::array<float, 3> bias_rads{0.0F, 0.0F, 0.0F};
  std::uint32_t timer = 0;
};

/// 0xEA reply: selector echo (0 model number, 1 serial, 2 model name, 3 options) and
/// 16 ASCII characters.
struct Gx2DeviceIdentifier {
  std::uint8_t selector = 0;
  std::string text; ///< exactly 16 characters as sent (padding kept)
};

using CbPacket = std::array<std::uint8_t, 43>;
using C2Packet = std::array<std::uint8_t, 31>;
using C1Packet = std::array<std::uint8_t, 31>;
using C4Packet = std::array<std::uint8_t, 8>;
using CdPacket = std::array<std::uint8_t, 19>;
using E9Packet = std::array<std::uint8_t, 7>;
using EaPacket = std::array<std::uint8_t, 20>;

// Replies (device -> host), checksum filled in.
CbPacket encode_cb(const Gx2Sample& sample); ///< uses accel, rate, mag, timer
C2Packet encode_c2(const Gx2Sample& sample); ///< uses accel, rate, timer
C1Packet encode_c1(const Gx2RawCounts& counts);
C4Packet encode_continuous_echo(std::uint8_t cc, std::uint32_t timer);
CdPacket encode_gyro_bias(const std::array<float, 3>& bias_rads, std::uint32_t timer);
E9Packet encode_firmware_version(std::uint32_t version);
/// `text` is padded with spaces to 16 characters; longer text throws std::invalid_argument.
EaPacket encode_device_identifier(std::uint8_t selector, std::string_view text);

// Requests (host -> device).
std::array<std::uint8_t, 4> encode_continuous_request(std::uint8_t cc); ///< C4 C1 29 cc
std::array<std::uint8_t, 5> encode_gyro_bias_request(std::uint16_t ms); ///< CD C1 29 tH tL
std::array<std::uint8_t, 2> encode_device_identifier_request(std::uint8_t selector); ///< EA s

// Decoders: nullopt unless the span is exactly one checksum-valid reply of that kind.
/// 0xC2 or 0xCB (mag NaN for 0xC2).
std::optional<Gx2Sample> decode_sample(std::span<const std::uint8_t> reply);
std::optional<Gx2RawCounts> decode_c1(std::span<const std::uint8_t> reply);
std::optional<Gx2ContinuousEcho> decode_continuous_echo(std::span<const std::uint8_t> reply);
std::optional<Gx2GyroBias> decode_gyro_bias(std::span<const std::uint8_t> reply);
std::optional<std::uint32_t> decode_firmware_version(std::span<const std::uint8_t> reply);
std::optional<Gx2DeviceIdentifier> decode_device_identifier(std::span<const std::uint8_t> reply);

// Big-endian field access, shared by the encoders and decoders.
std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t offset);
float read_f32(std::span<const std::uint8_t> bytes, std::size_t offset);
void write_u32(std::span<std::uint8_t> bytes, std::size_t offset, std::uint32_t value);
void write_f32(std::span<std::uint8_t> bytes, std::size_t offset, float value);

} // namespace fastrack::gx2

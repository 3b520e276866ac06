// The tool controller's register map (wire.md §3, "generic" profile with per-station
// overrides in config::ModbusMap): field names, widths, status bits, 32-bit packing.
#pragma once

#include <fastrack/config/station.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fastrack::toolctl {

enum class Table { Coil, DiscreteInput, Holding, Input };

/// One named field of the map: where it is and how many bits/registers it spans.
struct MapField {
  const char* name; ///< wire.md's name, e.g. "TORQUE_TARGET"
  Table table;
  int address;
  int width;
};

/// Every field of the map with this station's addresses (discrete inputs READY..ENABLED_ECHO
/// count as one 6-bit field).
std::vector<MapField> map_fields(const config::ModbusMap& map);

/// Throws std::invalid_argument naming the field if an address is outside 0..65535, a unit id
/// outside 1..247, or two fields of one table overlap (a config mismatch the tool must not see).
void validate_map(const config::ModbusMap& map);

/// Number of addresses each table needs (highest address + width), to size a server's tables.
struct MapExtent {
  int coils = 0;
  int discrete_inputs = 0;
  int holding = 0;
  int input = 0;
};
MapExtent map_extent(const config::ModbusMap& map);

/// STATUS_WORD bits, in the order of the discrete inputs READY..ENABLED_ECHO.
namespace status_bit {
inline constexpr std::uint16_t kReady = 1U << 0;
inline constexpr std::uint16_t kRunning = 1U << 1;
inline constexpr std::uint16_t kLastOk = 1U << 2;
inline constexpr std::uint16_t kLastNok = 1U << 3;
inline constexpr std::uint16_t kFault = 1U << 4;
inline constexpr std::uint16_t kEnabledEcho = 1U << 5;
inline constexpr int kCount = 6;
} // namespace status_bit

/// 32-bit values take two registers, high word first (wire.md §3).
inline std::array<std::uint16_t, 2> split_u32(std::uint32_t value) {
  return {static_cast<std::uint16_t>(value >> 16U), static_cast<std::uint16_t>(value & 0xFFFFU)};
}
inline std::uint32_t join_u32(std::uint16_t high, std::uint16_t low) {
  return (static_cast<std::uint32_t>(high) << 16U) | low;
}
inline std::array<std::uint16_t, 2> split_i32(std::int32_t value) {
  return split_u32(static_cast<std::uint32_t>(value));
}
inline std::int32_t join_i32(std::uint16_t high, std::uint16_t low) {
  return static_cast<std::int32_t>(join_u32(high, low));
}

} // namespace fastrack::toolctl

// Reads a set of input-register fields with as few requests as the map allows (internal):
// one request when they lie within one Modbus read (125 registers), else one per field.
#pragma once

#include "register_link.hpp"

#include <fastrack/toolctl/register_map.hpp>

#include <cstdint>
#include <map>
#include <vector>

namespace fastrack::toolctl::detail {

class InputSnapshot {
public:
  static InputSnapshot read(RegisterLink& link, const std::vector<MapField>& fields);
  std::uint16_t at(int address) const { return values_.at(address); }
  std::uint32_t u32(int address) const { return join_u32(at(address), at(address + 1)); }
  std::int32_t i32(int address) const { return join_i32(at(address), at(address + 1)); }

private:
  std::map<int, std::uint16_t> values_;
};

} // namespace fastrack::toolctl::detail

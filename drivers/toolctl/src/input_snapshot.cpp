#include "input_snapshot.hpp"

#include <algorithm>
#include <string>

namespace fastrack::toolctl::detail {

namespace {
constexpr int kMaxReadRegisters = 125; // Modbus application protocol v1.1b, function 0x04
}

InputSnapshot InputSnapshot::read(RegisterLink& link, const std::vector<MapField>& fields) {
  InputSnapshot snapshot;
  int first = fields.front().address;
  int end = first;
  for (const MapField& f : fields) {
    first = std::min(first, f.address);
    end = std::max(end, f.address + f.width);
  }
  if (end - first <= kMaxReadRegisters) {
    std::vector<std::uint16_t> block(static_cast<std::size_t>(end - first));
    const std::string name = std::string(fields.front().name) + ".." + fields.back().name;
    link.read_input_registers(first, end - first, block.data(), name.c_str());
    for (int a = first; a < end; ++a) {
      snapshot.values_[a] = block[static_cast<std::size_t>(a - first)];
    }
    return snapshot;
  }
  for (const MapField& f : fields) {
    std::uint16_t words[2] = {0, 0};
    link.read_input_registers(f.address, f.width, words, f.name);
    for (int i = 0; i < f.width; ++i) {
      snapshot.values_[f.address + i] = words[i];
    }
  }
  return snapshot;
}

} // namespace fastrack::toolctl::detail

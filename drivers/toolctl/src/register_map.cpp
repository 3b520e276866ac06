// The map's fields in one table, so validation, server sizing and messages agree.
#include <fastrack/toolctl/register_map.hpp>

#include <algorithm>
#include <stdexcept>

namespace fastrack::toolctl {

std::vector<MapField> map_fields(const config::ModbusMap& m) {
  return {
      {"TOOL_ENABLE", Table::Coil, m.coil_tool_enable, 1},
      {"RESULT_ACK", Table::Coil, m.coil_result_ack, 1},
      {"FAULT_RESET", Table::Coil, m.coil_fault_reset, 1},
      {"READY..ENABLED_ECHO", Table::DiscreteInput, m.discrete_base, status_bit::kCount},
      {"PSET_SELECT", Table::Holding, m.hr_pset_select, 1},
      {"TORQUE_TARGET", Table::Holding, m.hr_torque_target, 2},
      {"BOLT_INDEX", Table::Holding, m.hr_bolt_index, 1},
      {"WATCHDOG", Table::Holding, m.hr_watchdog, 1},
      {"STATUS_WORD", Table::Input, m.ir_status_word, 1},
      {"PSET_ACTIVE", Table::Input, m.ir_pset_active, 1},
      {"RESULT_SEQ", Table::Input, m.ir_result_seq, 2},
      {"RESULT", Table::Input, m.ir_result, 1},
      {"TORQUE_STATUS", Table::Input, m.ir_torque_status, 1},
      {"ANGLE_STATUS", Table::Input, m.ir_angle_status, 1},
      {"FINAL_TORQUE", Table::Input, m.ir_final_torque, 2},
      {"FINAL_ANGLE", Table::Input, m.ir_final_angle, 2},
      {"RESULT_PSET", Table::Input, m.ir_result_pset, 1},
      {"ERROR_CODE", Table::Input, m.ir_error_code, 1},
  };
}

void validate_map(const config::ModbusMap& map) {
  if (map.unit < 1 || map.unit > 247) {
    throw std::invalid_argument("tool.modbus.unit " + std::to_string(map.unit) +
                                " is not a Modbus unit id 1..247");
  }
  const std::vector<MapField> fields = map_fields(map);
  for (const MapField& f : fields) {
    if (f.address < 0 || f.address + f.width > 65536) {
      throw std::invalid_argument(std::string("Modbus map: ") + f.name + " at address " +
                                  std::to_string(f.address) + " is outside 0..65535");
    }
  }
  for (std::size_t i = 0; i < fields.size(); ++i) {
    for (std::size_t j = i + 1; j < fields.size(); ++j) {
      const MapField& a = fields[i];
      const MapField& b = fields[j];
      const bool overlap =
          a.table == b.table && a.address < b.address + b.width && b.address < a.address + a.width;
      if (overlap) {
        throw std::invalid_argument(std::string("Modbus map: ") + a.name + " at " +
                                    std::to_string(a.address) + " overlaps " + b.name + " at " +
                                    std::to_string(b.address));
      }
    }
  }
}

MapExtent map_extent(const config::ModbusMap& map) {
  MapExtent extent;
  for (const MapField& f : map_fields(map)) {
    int& n = f.table == Table::Coil            ? extent.coils
             : f.table == Table::DiscreteInput ? extent.discrete_inputs
             : f.table == Table::Holding       ? extent.holding
                                               : extent.input;
    n = std::max(n, f.address + f.width);
  }
  return extent;
}

} // namespace fastrack::toolctl

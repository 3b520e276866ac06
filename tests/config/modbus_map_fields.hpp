// Every field of ModbusMap, listed here independently of the library's own
// table so a test notices when the writer or the reader leaves one out.
#pragma once

#include <fastrack/config/station.hpp>

#include <utility>
#include <vector>

namespace fastrack::config::test {

inline std::vector<std::pair<const char*, int ModbusMap::*>> modbus_map_fields() {
  return {{"unit", &ModbusMap::unit},
          {"coil_tool_enable", &ModbusMap::coil_tool_enable},
          {"coil_result_ack", &ModbusMap::coil_result_ack},
          {"coil_fault_reset", &ModbusMap::coil_fault_reset},
          {"discrete_base", &ModbusMap::discrete_base},
          {"hr_pset_select", &ModbusMap::hr_pset_select},
          {"hr_torque_target", &ModbusMap::hr_torque_target},
          {"hr_bolt_index", &ModbusMap::hr_bolt_index},
          {"hr_watchdog", &ModbusMap::hr_watchdog},
          {"ir_status_word", &ModbusMap::ir_status_word},
          {"ir_pset_active", &ModbusMap::ir_pset_active},
          {"ir_result_seq", &ModbusMap::ir_result_seq},
          {"ir_result", &ModbusMap::ir_result},
          {"ir_torque_status", &ModbusMap::ir_torque_status},
          {"ir_angle_status", &ModbusMap::ir_angle_status},
          {"ir_final_torque", &ModbusMap::ir_final_torque},
          {"ir_final_angle", &ModbusMap::ir_final_angle},
          {"ir_result_pset", &ModbusMap::ir_result_pset},
          {"ir_error_code", &ModbusMap::ir_error_code}};
}

} // namespace fastrack::config::test

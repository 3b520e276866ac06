// The Modbus register map's keys in [tool.modbus]: one table for reading,
// writing and checking, so the three cannot drift apart.
#pragma once

#include <fastrack/config/station.hpp>

#include <array>

namespace fastrack::config::detail {

enum class ModbusTable { Unit, Coil, Discrete, Holding, Input };

struct ModbusField {
  const char* name;
  int ModbusMap::*member;
  ModbusTable table;
  int width; ///< registers / bits it takes (32-bit values take two)
};

// wire.md §3: 0-based PDU addresses; the discrete inputs READY .. ENABLED_ECHO
// are six bits from discrete_base.
inline constexpr std::array<ModbusField, 19> kModbusFields{{
    {"unit", &ModbusMap::unit, ModbusTable::Unit, 1},
    {"coil_tool_enable", &ModbusMap::coil_tool_enable, ModbusTable::Coil, 1},
    {"coil_result_ack", &ModbusMap::coil_result_ack, ModbusTable::Coil, 1},
    {"coil_fault_reset", &ModbusMap::coil_fault_reset, ModbusTable::Coil, 1},
    {"discrete_base", &ModbusMap::discrete_base, ModbusTable::Discrete, 6},
    {"hr_pset_select", &ModbusMap::hr_pset_select, ModbusTable::Holding, 1},
    {"hr_torque_target", &ModbusMap::hr_torque_target, ModbusTable::Holding, 2},
    {"hr_bolt_index", &ModbusMap::hr_bolt_index, ModbusTable::Holding, 1},
    {"hr_watchdog", &ModbusMap::hr_watchdog, ModbusTable::Holding, 1},
    {"ir_status_word", &ModbusMap::ir_status_word, ModbusTable::Input, 1},
    {"ir_pset_active", &ModbusMap::ir_pset_active, ModbusTable::Input, 1},
    {"ir_result_seq", &ModbusMap::ir_result_seq, ModbusTable::Input, 2},
    {"ir_result", &ModbusMap::ir_result, ModbusTable::Input, 1},
    {"ir_torque_status", &ModbusMap::ir_torque_status, ModbusTable::Input, 1},
    {"ir_angle_status", &ModbusMap::ir_angle_status, ModbusTable::Input, 1},
    {"ir_final_torque", &ModbusMap::ir_final_torque, ModbusTable::Input, 2},
    {"ir_final_angle", &ModbusMap::ir_final_angle, ModbusTable::Input, 2},
    {"ir_result_pset", &ModbusMap::ir_result_pset, ModbusTable::Input, 1},
    {"ir_error_code", &ModbusMap::ir_error_code, ModbusTable::Input, 1},
}};

} // namespace fastrack::config::detail

// The per-transport halves of new_modbus_context (internal).
#pragma once

#include <fastrack/toolctl/modbus_context.hpp>

namespace fastrack::toolctl::detail {

ModbusContext new_tcp_context(const Endpoint& endpoint);
ModbusContext new_rtu_context(const Endpoint& endpoint);

} // namespace fastrack::toolctl::detail

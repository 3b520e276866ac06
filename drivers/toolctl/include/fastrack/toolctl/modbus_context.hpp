// A libmodbus context owned by a unique_ptr, made for an endpoint's transport.
#pragma once

#include <fastrack/toolctl/endpoint.hpp>

#include <modbus/modbus.h>

#include <memory>

namespace fastrack::toolctl {

struct ModbusContextFree {
  void operator()(modbus_t* ctx) const;
};
using ModbusContext = std::unique_ptr<modbus_t, ModbusContextFree>;

/// A context for the endpoint's transport, not yet connected (or listening); throws
/// std::runtime_error with libmodbus's error text.
ModbusContext new_modbus_context(const Endpoint& endpoint);

/// "Connection refused" etc. for the errno left by a failed libmodbus call.
std::string modbus_error_text(int error_number);

} // namespace fastrack::toolctl

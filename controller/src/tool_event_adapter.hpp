// The seam between the tool-controller driver and the interlock: toolctl reports
// what it read over Modbus, the interlock takes its own (pure) input types.
#pragma once

#include <fastrack/interlock/inputs.hpp>
#include <fastrack/toolctl/tool_events.hpp>

namespace fastrack::controller {

/// STATUS_WORD bits and PSET_ACTIVE of one poll.
interlock::ToolStatus to_interlock(const toolctl::ToolStatus& status);
/// What the driver wrote for a command (the key) and what it read back.
interlock::PsetReadback to_interlock(const toolctl::ToolPsetReadback& readback);
/// A new result block (RESULT_SEQ changed).
interlock::ToolResult to_interlock(const toolctl::ToolResult& result);

} // namespace fastrack::controller

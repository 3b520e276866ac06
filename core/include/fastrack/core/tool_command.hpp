// What the interlock wants the tool controller to do (architecture.md, "Data
// types at the seams"; the torque in wire.md §3's unit).
#pragma once

#include <fastrack/core/track_state.hpp>

#include <cstdint>

namespace fastrack {

struct ToolCommand {
  bool enable = false;
  BoltIndex bolt = kNoBolt;
  int sequence_index = -1; ///< position in the station's sequence
  int pset = 0;
  std::int32_t torque_cnm = 0; ///< 0.01 N·m (wire.md §3)
};

} // namespace fastrack

// libFuzzer target: candump -l lines and imu.log lines. A line that parses must format
// back to a line that parses to the same record (and is then a fixed point).
#include <fastrack/protocol/candump.hpp>
#include <fastrack/session/imu_log.hpp>
#include <fastrack/session/session_error.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fp = fastrack::protocol;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  try {
    const fp::CandumpRecord r = fp::parse_candump_line(line);
    const std::string once = fp::format_candump_line(r.t, r.iface, r.frame);
    const fp::CandumpRecord again = fp::parse_candump_line(once);
    if (again.t != r.t || again.iface != r.iface || !(again.frame == r.frame)) {
      std::abort();
    }
    if (fp::format_candump_line(again.t, again.iface, again.frame) != once) {
      std::abort();
    }
  } catch (const fp::CandumpParseError& e) {
    if (e.column() == 0 || e.column() > size + 1) {
      std::abort(); // the column must point into the line (or just past its end)
    }
  }
  try {
    fastrack::session::ImuLogChunk chunk;
    fastrack::session::parse_imu_log_line(line, chunk, "fuzz", 1);
    std::string out;
    fastrack::session::append_imu_log_line(out, chunk.t, chunk.tx, chunk.bytes);
    fastrack::session::ImuLogChunk back;
    fastrack::session::parse_imu_log_line(out, back, "fuzz", 1);
    if (back.t != chunk.t || back.tx != chunk.tx || back.bytes != chunk.bytes) {
      std::abort();
    }
  } catch (const fastrack::session::SessionError& e) {
    if (e.column() > size + 1) {
      std::abort();
    }
  }
  return 0;
}

// libFuzzer entry point for the station file loader. A finding is anything
// but a ConfigError: another exception, a sanitizer report, a crash, or a
// station that loads but does not survive format_station() -> parse_station().
#include <fastrack/config/station.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const fastrack::config::Station station = fastrack::config::parse_station(text, "fuzz.toml");
    const fastrack::config::Station again = fastrack::config::parse_station(
        fastrack::config::format_station(station), "formatted.toml");
    if (!(again == station)) {
      std::abort(); // the writer lost or changed something the loader accepted
    }
  } catch (const fastrack::config::ConfigError&) {
    // the expected outcome for bad input
  }
  return 0;
}

// libFuzzer target: Gx2StreamParser over arbitrary bytes in arbitrary chunks.
// Checks, beyond "no crash / no UB": every delivered reply has its command's length and
// a valid checksum, and every byte fed is accounted for (in a reply, skipped, or pending).
#include <fastrack/protocol/gx2.hpp>

#include <cstdint>
#include <cstdlib>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace gx2 = fastrack::gx2;
  if (size == 0) {
    return 0;
  }
  // The first byte chooses the chunk size, so the fuzzer explores every split.
  const std::size_t chunk = 1 + data[0] % 64;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);
  gx2::Gx2StreamParser parser;
  gx2::TimerUnwrapper unwrapper;
  gx2::DeviceClock clock;
  std::uint64_t in_replies = 0;
  std::uint64_t last = 0;
  bool first = true;
  for (std::size_t pos = 0; pos < stream.size(); pos += chunk) {
    const std::size_t n = std::min(chunk, stream.size() - pos);
    parser.feed(stream.subspan(pos, n), [&](const gx2::Gx2Reply& r) {
      if (r.bytes.size() != gx2::reply_length(r.command) || !gx2::checksum_ok(r.bytes)) {
        std::abort();
      }
      in_replies += r.bytes.size();
      if (const auto s = gx2::decode_sample(r.bytes)) {
        const std::uint64_t ticks = unwrapper.unwrap(s->timer);
        if (!first && ticks < last) {
          std::abort(); // unwrapped time never goes back
        }
        first = false;
        last = ticks;
        const fastrack::TimeNs t = clock.map(ticks, static_cast<fastrack::TimeNs>(pos) * 1000);
        (void)gx2::to_imu_sample(*s, ticks, t, t, 0);
      }
    });
  }
  const auto& c = parser.counters();
  if (in_replies + c.bytes_skipped + parser.pending() != stream.size()) {
    std::abort();
  }
  if (c.resyncs > c.bytes_skipped) {
    std::abort();
  }
  return 0;
}

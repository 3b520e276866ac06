// Splits a 3DM-GX2 byte stream (any chunking) into complete, checksum-valid replies.
// Dispatch is on the header byte by its known reply length; a checksum failure or a
// byte that starts no known reply drops ONE byte and the search goes on from the next
// one (wire.md §1: "resynchronise on checksum failure by sliding one byte").
// Fixed buffer: no allocation per byte or per packet.
#pragma once

#include <fastrack/protocol/gx2_packet.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace fastrack::gx2 {

/// One complete reply. `bytes` (header .. checksum) is valid only during the callback.
struct Gx2Reply {
  std::uint8_t command = 0;
  std::span<const std::uint8_t> bytes;
};

class Gx2StreamParser {
public:
  struct Counters {
    std::uint64_t packets = 0;         ///< checksum-valid replies delivered
    std::uint64_t checksum_errors = 0; ///< known header byte, full length, wrong checksum
    std::uint64_t resyncs = 0;         ///< runs of dropped bytes (each loss of sync counts once)
    std::uint64_t bytes_skipped = 0;   ///< bytes dropped while resynchronising
  };

  /// Feeds bytes; calls `on_reply(const Gx2Reply&)` for every complete valid reply,
  /// in stream order. Bytes of an incomplete reply are kept for the next call.
  template <class F>
  void feed(std::span<const std::uint8_t> bytes, F&& on_reply) {
    for (const std::uint8_t b : bytes) {
      buffer_[length_++] = b;
      drain(on_reply);
    }
  }

  const Counters& counters() const { return counters_; }
  /// Bytes held back as the start of a reply not yet complete.
  std::size_t pending() const { return length_; }
  /// Forgets pending bytes (e.g. after flushing the port); counters are kept.
  void clear() {
    length_ = 0;
    skipping_ = false;
  }

private:
  template <class F>
  void drain(F& on_reply) {
    while (length_ > 0) {
      const std::size_t need = reply_length(buffer_[0]);
      if (need == 0) {
        drop_one();
        continue;
      }
      if (length_ < need) {
        return;
      }
      const std::span<const std::uint8_t> reply(buffer_.data(), need);
      if (!checksum_ok(reply)) {
        ++counters_.checksum_errors;
        drop_one();
        continue;
      }
      ++counters_.packets;
      skipping_ = false;
      on_reply(Gx2Reply{buffer_[0], reply});
      consume(need);
    }
  }

  void drop_one() {
    if (!skipping_) {
      ++counters_.resyncs;
      skipping_ = true;
    }
    ++counters_.bytes_skipped;
    consume(1);
  }

  void consume(std::size_t n) {
    length_ -= n;
    if (length_ > 0) {
      std::memmove(buffer_.data(), buffer_.data() + n, length_);
    }
  }

  std::array<std::uint8_t, kMaxReplyLength> buffer_{};
  std::size_t length_ = 0;
  bool skipping_ = false;
  Counters counters_;
};

} // namespace fastrack::gx2

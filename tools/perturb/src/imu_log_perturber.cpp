// Taps written into imu.log: the GX2 stream parsed as the session reader parses it,
// each sample timed by the same clocks, the packets edited in place.
#include <fastrack/core/units.hpp>
#include <fastrack/perturb/imu_log_perturber.hpp>
#include <fastrack/perturb/random_source.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/imu_log.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <deque>
#include <numbers>
#include <span>

namespace fastrack::perturb {

namespace {

// Byte offsets of the fields in 0xC2 and 0xCB (wire.md §1): accel at 1, rate at 13.
constexpr std::size_t kAccelOffset = 1;
constexpr std::size_t kRateOffset = 13;

/// A line read but not yet written: its bytes may still belong to a packet the parser
/// has not completed.
struct HeldChunk {
  session::ImuLogChunk chunk;
  std::uint64_t first_byte = 0; ///< index of chunk.bytes[0] in the rx byte stream
};

/// Adds `delta` to a reading and cuts it at ±range; a reading the sensor gave beyond
/// the range (another sensor's data written as GX2 packets) is kept as it is.
float add_clipped(float reading, double delta, double range, bool& clipped) {
  const double lo = std::min(-range, static_cast<double>(reading));
  const double hi = std::max(range, static_cast<double>(reading));
  const double v = static_cast<double>(reading) + delta;
  if (v < lo || v > hi) {
    clipped = true;
  }
  return static_cast<float>(std::clamp(v, lo, hi));
}

class ImuLogEditor {
public:
  ImuLogEditor(const std::filesystem::path& out, const ImuPerturbSettings& settings,
               TapSchedule& taps, RandomSource& rng,
               const std::function<bool(std::uint64_t)>& allowed)
      : writer_(out)
      , settings_(settings)
      , clock_(settings.wire_time)
      , taps_(taps)
      , rng_(rng)
      , allowed_(allowed) {}

  void add(session::ImuLogChunk&& chunk) {
    ++counts_.lines;
    if (chunk.tx) {
      held_.push_back({std::move(chunk), fed_});
      release();
      return;
    }
    held_.push_back({std::move(chunk), fed_});
    HeldChunk& h = held_.back();
    const TimeNs arrival = h.chunk.t;
    for (std::size_t i = 0; i < h.chunk.bytes.size(); ++i) {
      const std::uint64_t at = fed_ + i;
      parser_.feed(std::span<const std::uint8_t>(&h.chunk.bytes[i], 1),
                   [&](const gx2::Gx2Reply& reply) { on_reply(reply, at, arrival); });
    }
    fed_ += h.chunk.bytes.size();
    release();
  }

  ImuPerturbCounts finish() {
    for (const HeldChunk& h : held_) {
      writer_.write(h.chunk.t, h.chunk.tx, h.chunk.bytes);
    }
    held_.clear();
    writer_.flush();
    return counts_;
  }

private:
  void on_reply(const gx2::Gx2Reply& reply, std::uint64_t last_byte, TimeNs arrival) {
    const std::optional<gx2::Gx2Sample> s = gx2::decode_sample(reply.bytes);
    if (!s) {
      return; // not an inertial sample: passed on untouched
    }
    const std::uint64_t index = counts_.samples++;
    const TimeNs t = clock_.map(unwrapper_.unwrap(s->timer), arrival);
    taps_.on_sample(index, t, allowed_(index), rng_);
    const TapSchedule::Disturbance d = taps_.at(t);
    if (!d.any) {
      return;
    }
    std::array<std::uint8_t, gx2::kMaxReplyLength> packet{};
    const std::size_t n = reply.bytes.size();
    std::copy(reply.bytes.begin(), reply.bytes.end(), packet.begin());
    const std::span<std::uint8_t> bytes(packet.data(), n);
    bool clipped = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto axis = static_cast<Eigen::Index>(k);
      gx2::write_f32(bytes, kAccelOffset + 4 * k,
                     add_clipped(s->accel_g[k], d.accel_g[axis], settings_.accel_range_g, clipped));
      gx2::write_f32(bytes, kRateOffset + 4 * k,
                     add_clipped(s->rate_rads[k], d.rate_dps[axis] * kRadPerDeg,
                                 settings_.gyro_range_dps * kRadPerDeg, clipped));
    }
    // wire.md §1: uint16 sum of the preceding bytes, MSB first.
    const std::uint16_t sum = gx2::checksum(bytes.first(n - 2));
    packet[n - 2] = static_cast<std::uint8_t>(sum >> 8U);
    packet[n - 1] = static_cast<std::uint8_t>(sum & 0xFFU);
    ++counts_.changed_samples;
    if (clipped) {
      ++counts_.clipped_samples;
      taps_.count_clipped(t);
    }
    put_back(bytes, last_byte + 1 - n);
  }

  /// Writes the edited packet over the held lines it came in.
  void put_back(std::span<const std::uint8_t> packet, std::uint64_t first) {
    std::size_t k = 0;
    for (HeldChunk& h : held_) {
      if (h.chunk.tx) {
        continue;
      }
      const std::uint64_t end = h.first_byte + h.chunk.bytes.size();
      while (k < packet.size() && first + k >= h.first_byte && first + k < end) {
        h.chunk.bytes[static_cast<std::size_t>(first + k - h.first_byte)] = packet[k];
        ++k;
      }
    }
  }

  /// Writes the lines no pending packet can reach any more.
  void release() {
    const std::uint64_t settled = fed_ - parser_.pending();
    while (!held_.empty()) {
      const HeldChunk& h = held_.front();
      if (!h.chunk.tx && h.first_byte + h.chunk.bytes.size() > settled) {
        return;
      }
      writer_.write(h.chunk.t, h.chunk.tx, h.chunk.bytes);
      held_.pop_front();
    }
  }

  session::ImuLogWriter writer_;
  ImuPerturbSettings settings_;
  gx2::Gx2StreamParser parser_;
  gx2::TimerUnwrapper unwrapper_;
  gx2::DeviceClock clock_;
  TapSchedule& taps_;
  RandomSource& rng_;
  const std::function<bool(std::uint64_t)>& allowed_;
  std::deque<HeldChunk> held_;
  std::uint64_t fed_ = 0;
  ImuPerturbCounts counts_;
};

} // namespace

ImuPerturbCounts perturb_imu_log(const std::filesystem::path& in, const std::filesystem::path& out,
                                 const ImuPerturbSettings& settings, TapSchedule& taps,
                                 RandomSource& rng,
                                 const std::function<bool(std::uint64_t)>& allowed) {
  session::ImuLogReader reader(in);
  ImuLogEditor editor(out, settings, taps, rng, allowed);
  session::ImuLogChunk chunk;
  while (reader.next(chunk)) {
    editor.add(std::move(chunk));
    chunk = session::ImuLogChunk{};
  }
  return editor.finish();
}

} // namespace fastrack::perturb

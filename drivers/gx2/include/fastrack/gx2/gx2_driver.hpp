// Host driver for the MicroStrain 3DM-GX2 on a serial port (wire.md §1).
//
// Opens the port, runs the manufacturer's start-up (FA, settle, flush, E9, EA 02,
// C4 C1 29 cc with the echo checked), then turns the packet stream into ImuSamples
// stamped with host arrival time and device time. A lost line (EOF, EIO, ENXIO: the
// adapter unplugged, or a pty master closed) or a silent one is reopened with
// back-off and the start-up runs again. Everything runs on the caller's io_context;
// nothing blocks it.
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/protocol/gx2.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace fastrack::gx2 {

struct Gx2DriverParams {
  std::string port = "/dev/ttyUSB0";            ///< device path; a symlink to a pty slave is fine
  int baud = 115200;                            ///< 8N1 (wire.md §1)
  std::uint8_t packet = AccelRateMag;           ///< streamed reply: 0xCB or 0xC2
  bool identify = true;                         ///< ask E9 and EA 02 during start-up
  std::chrono::milliseconds settle{50};         ///< after FA, before flushing input
  std::chrono::milliseconds reply_timeout{300}; ///< for each start-up reply
  int startup_attempts = 3;                     ///< start-up tries per opened port
  std::chrono::milliseconds silence_timeout{1000}; ///< streaming without a sample = lost
  std::chrono::milliseconds backoff_initial{100};  ///< first reconnect delay
  std::chrono::milliseconds backoff_max{2000};     ///< the delay doubles up to this
};

enum class Gx2EventKind {
  Connected,     ///< port opened and configured
  Identified,    ///< E9/EA answered: detail "firmware N, model NAME"
  Streaming,     ///< C4 echo checked: samples follow
  Lost,          ///< line lost or silent; detail names the cause; a reconnect follows
  OpenFailed,    ///< the port could not be opened; detail names the error
  StartupFailed, ///< no valid answer after startup_attempts
};

struct Gx2Event {
  Gx2EventKind kind = Gx2EventKind::Connected;
  TimeNs t = 0; ///< host steady clock
  std::string detail;
};

const char* to_string(Gx2EventKind kind);

struct Gx2DriverCounters {
  Gx2StreamParser::Counters parser; ///< packets, checksum errors, resyncs, bytes skipped
  std::uint64_t samples = 0;        ///< ImuSamples delivered
  std::uint64_t bytes_received = 0;
  std::uint64_t connects = 0; ///< successful opens
  std::uint64_t losses = 0;   ///< Lost events
};

struct Gx2Handlers {
  std::function<void(const ImuSample&)> on_sample;
  std::function<void(const Gx2Event&)> on_event;
  /// Every received chunk as read, with its arrival time (for imu.log recording).
  std::function<void(TimeNs, std::span<const std::uint8_t>)> on_rx_bytes;
  /// Every request written to the device, at the time it was queued.
  std::function<void(TimeNs, std::span<const std::uint8_t>)> on_tx_bytes;
};

class Gx2Driver {
public:
  Gx2Driver(boost::asio::io_context& io, Gx2DriverParams params, Gx2Handlers handlers);
  ~Gx2Driver();
  Gx2Driver(const Gx2Driver&) = delete;
  Gx2Driver& operator=(const Gx2Driver&) = delete;

  /// Opens the port and starts; returns at once (errors arrive as events).
  void start();
  /// Sends FA when streaming, closes the port and cancels every timer.
  void stop();

  const Gx2DriverCounters& counters() const { return counters_; }
  bool streaming() const { return phase_ == Phase::Streaming; }
  const Gx2DriverParams& params() const { return params_; }

private:
  enum class Phase { Closed, Settling, AwaitFirmware, AwaitModel, AwaitEcho, Streaming };

  template <class F>
  auto guarded(F&& f);
  void open_port();
  void close_port();
  void schedule_reconnect();
  void begin_startup();
  void after_settle();
  void request_stream();
  void arm_phase_timer(std::chrono::milliseconds delay, void (Gx2Driver::*next)());
  void lose(const std::string& cause);
  void read_more();
  void on_bytes(std::size_t n);
  void on_reply(const Gx2Reply& reply, TimeNs arrival);
  void on_inertial(std::span<const std::uint8_t> bytes, TimeNs arrival);
  void arm_silence_watch();
  void send(std::span<const std::uint8_t> bytes);
  void write_next();
  void emit(Gx2EventKind kind, std::string detail);
  void enter(Phase phase);

  Gx2DriverParams params_;
  Gx2Handlers handlers_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer phase_timer_;
  boost::asio::steady_timer silence_timer_;
  boost::asio::steady_timer reconnect_timer_;
  std::array<std::uint8_t, 4096> rx_{};
  std::deque<std::vector<std::uint8_t>> tx_queue_;
  bool writing_ = false;
  bool stopped_ = true;
  Phase phase_ = Phase::Closed;
  std::shared_ptr<int> life_ = std::make_shared<int>(0); ///< expires with the driver
  std::uint64_t generation_ = 0;  ///< bumps on every close, so stale completions are ignored
  std::uint64_t phase_token_ = 0; ///< bumps on every phase change, so stale timeouts are ignored
  int attempt_ = 0;
  std::chrono::milliseconds backoff_;
  Gx2StreamParser parser_;
  TimerUnwrapper unwrapper_;
  DeviceClock clock_;
  std::uint32_t firmware_ = 0;
  TimeNs last_sample_arrival_ = 0;
  Gx2DriverCounters counters_;
};

} // namespace fastrack::gx2

// The tightening-tool controller driver: a libmodbus client on its own thread that turns the
// latest ToolCommand into the per-bolt sequence of wire.md §3 and reports ToolEvents.
//
//   ToolController tool(params_from_station(station));
//   tool.set_event_handler([&io](ToolEvent e) {       // called on the driver's thread
//     boost::asio::post(io, [e = std::move(e)] { /* interlock, journal */ });
//   });
//   tool.start();
//   tool.post(command);                               // from the io_context; never blocks
//
// Per bolt: enable off → PSET_SELECT, TORQUE_TARGET, BOLT_INDEX → PSET_ACTIVE read back
// (must equal the Pset) → TOOL_ENABLE on (only if the command says enable and the controller
// is READY without FAULT) → poll STATUS_WORD / RESULT_SEQ → on a new RESULT_SEQ: enable off,
// read the result block, pulse RESULT_ACK, report ToolResult.
//
// The endpoint picks the backend (backend table, tool_backend.hpp): tcp:// and rtu: run the
// Modbus cycle above, openprotocol:// the Open Protocol client (op_driver.cpp): per bolt 0042
// disable, 0050 part id, 0018 Pset confirmed by 0015, 0043 enable, 0061 result acked, 0042.
// Both report the same ToolEvents, so the interlock does not know which protocol runs.
//
// After a result the driver will not enable again until the interlock decides again: it
// re-arms on a command with enable = false or with another (bolt, sequence_index, pset,
// torque). So a NOK retry at the same bolt needs one enable = false in between (it counts even
// if the next command replaces it before the driver looks). The same holds after the
// controller dropped enable by itself.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/core/tool_command.hpp>
#include <fastrack/toolctl/endpoint.hpp>
#include <fastrack/toolctl/tool_events.hpp>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace fastrack::toolctl {

struct ToolControllerParams {
  std::string endpoint = "tcp://127.0.0.1:1502"; ///< tcp://HOST:PORT or rtu:DEVICE?baud=…
  config::ModbusMap map;                         ///< addresses (wire.md §3 defaults)
  double poll_period_ms = 20.0;                  ///< STATUS_WORD / RESULT_SEQ poll
  /// The poll while TOOL_ENABLE is on: RUNNING must be seen within 20 ms of the controller
  /// raising it (issue 12), so the period plus one exchange stays under that.
  double enabled_poll_period_ms = 10.0;
  double watchdog_period_ms = 100.0;       ///< WATCHDOG increment; wire.md: at least every 250 ms
  double response_timeout_ms = 100.0;      ///< per request; bounds fault detection
  double reconnect_min_ms = 50.0;          ///< first reconnect delay, doubled per failure
  double reconnect_max_ms = 1000.0;        ///< ... up to this
  double pset_readback_timeout_ms = 500.0; ///< fault if PSET_ACTIVE ≠ Pset for this long
  // Open Protocol only (openprotocol://).
  config::OpenProtocolConfig open_protocol; ///< [tool.openprotocol]
  double answer_timeout_ms = 10000.0; ///< per request before a resend (spec: ≈ 10 s over TCP)
  int max_resends = 3;                ///< then the link counts as lost (spec: 3)
  double send_timeout_ms = 1000.0;    ///< unacknowledged TCP data this long: link lost
};

/// Endpoint and map from [tool], watchdog period from [interlock].
ToolControllerParams params_from_station(const config::Station& station);

class ToolSession;
namespace detail {
class ToolBackend;
class ModbusBackend;
class OpDriver;
} // namespace detail

class ToolController {
public:
  /// Validates endpoint and map (throws EndpointError / std::invalid_argument); does not connect.
  explicit ToolController(ToolControllerParams params);
  ~ToolController();
  ToolController(const ToolController&) = delete;
  ToolController& operator=(const ToolController&) = delete;

  /// Called on the driver's thread for every event; set it before start(). Must not block.
  void set_event_handler(std::function<void(ToolEvent)> handler);

  /// Starts the driver thread (connects, reconnects with backoff, runs the cycle).
  void start();
  /// Writes enable off if the link is up, then stops the thread. Idempotent.
  void stop();

  /// The interlock's wish; thread-safe, never blocks on I/O, the latest command wins.
  void post(const ToolCommand& command);
  /// The part (VIN) of the cycle; thread-safe. Open Protocol sends it as MID 0050 while the
  /// tool is disabled, before the next Pset; the Modbus map has no field for it.
  void select_part(std::string part_id);

  /// Time of the last successful Modbus exchange (steady clock), 0 if none yet.
  TimeNs last_good_exchange() const { return last_good_.load(); }
  bool link_up() const { return link_up_.load(); }
  /// Successful Modbus exchanges since start() (a counter: a fault clears after N of them).
  std::uint64_t good_exchanges() const { return good_exchanges_.load(); }
  /// The interlock's freshness check: link up and an exchange within max_age of now.
  bool fresh(TimeNs now, TimeNs max_age) const;

  const ToolControllerParams& params() const { return params_; }
  const Endpoint& endpoint() const { return endpoint_; }

  /// The clock of every timestamp here (steady, ns), the host clock stationd uses.
  static TimeNs now();

private:
  friend class ToolSession;
  friend class detail::ModbusBackend;
  friend class detail::OpDriver;
  struct Mailbox {
    ToolCommand command;
    std::string part_id; ///< select_part()'s latest
    TimeNs posted_at = 0;
    std::uint64_t generation = 0;
    /// A command with enable = false was posted since the driver last looked, even if a
    /// later command replaced it: a decision that re-arms after a result.
    bool disable_seen = false;
  };

  void run(); ///< the Modbus driver thread's body
  void emit(ToolEvent event);
  Mailbox take_mailbox();
  /// Sleeps until `deadline`, stop(), or (if `seen_generation` is given) a newer command;
  /// true if stopping.
  bool wait_until(TimeNs deadline, std::optional<std::uint64_t> seen_generation);

  ToolControllerParams params_;
  Endpoint endpoint_;
  std::function<void(ToolEvent)> handler_;

  std::mutex mutex_;
  std::condition_variable wake_;
  Mailbox mailbox_;
  bool stopping_ = false;

  std::atomic<TimeNs> last_good_{0};
  std::atomic<std::uint64_t> good_exchanges_{0};
  std::atomic<bool> link_up_{false};
  std::unique_ptr<detail::ToolBackend> backend_;
  std::thread thread_;
};

} // namespace fastrack::toolctl

// The station file (wire.md §5): geometry of the balancer, the tool and the
// workpiece, the fastening sequence, and the optional tuning sections.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fastrack::config {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>; ///< scalar first: w, x, y, z

/// Any error in a station (or scenario) file. what() reads
/// "FILE:LINE: KEY: message", so a person can go straight to the place.
class ConfigError : public std::runtime_error {
public:
  ConfigError(std::string file, int line, std::string key, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

private:
  std::string file_;
  int line_;
  std::string key_;
};

struct ImuConfig {
  std::string port = "/dev/ttyUSB0";
  int baud = 115200;
  std::string packet = "CB"; ///< "CB" (with magnetometer) or "C2"
  double rate_hz = 100.0;
  /// Gyro full scale, °/s: the standard 3DM-GX2 is ±300 °/s (MicroStrain also sold
  /// ±75 and ±1200 °/s parts). Readings at the range are clipped (fusion handles them).
  double gyro_range_dps = 300.0;
  Quat mounting{1.0, 0.0, 0.0, 0.0}; ///< IMU frame -> tool frame
  Vec3 lever_arm{0.0, 0.0, 0.0};     ///< m, IMU position in the tool frame from the tracked point

  bool operator==(const ImuConfig&) const = default;
};

/// [calibration]: per-axis accelerometer model S = G·A + B (Ch. 3) plus an
/// optional misalignment (9-parameter model), and the gyro bias/gain.
struct CalibrationConfig {
  Vec3 accel_gain{1.0, 1.0, 1.0};
  Vec3 accel_bias{0.0, 0.0, 0.0};                                      ///< m/s²
  std::array<double, 9> accel_misalignment{1, 0, 0, 0, 1, 0, 0, 0, 1}; ///< row-major
  Vec3 gyro_gain{1.0, 1.0, 1.0};
  Vec3 gyro_bias{0.0, 0.0, 0.0}; ///< rad/s

  bool operator==(const CalibrationConfig&) const = default;
};

/// The encoders' heartbeat producer period (wire.md §2): a consumer time must be longer,
/// or a healthy node counts as lost between two heartbeats.
inline constexpr double kHeartbeatProducerMs = 100.0;
/// The longest consumer time that keeps issue 12's bound, tool off ≤ 300 ms after the
/// balancer's last heartbeat: the loss is seen by the balancer's validity check (every
/// 5 ms) and acted on by stationd's watchdog (every 10 ms), then the enable write; 250 ms
/// leaves 50 ms for that and a loaded host. The default, 200 ms (two producer periods),
/// leaves 100 ms and still lets a heartbeat be up to 100 ms late.
inline constexpr double kHeartbeatTimeoutMaxMs = 250.0;

struct BalancerConfig {
  std::string can = "socketcan:can0"; ///< "socketcan:IFACE" or "unix:PATH"
  int node_length = 0x11;
  int node_alpha = 0x12;
  int node_beta = 0x13;
  Vec3 pivot{0.0, 0.0, 2.0};  ///< m, fixed frame
  double length_offset = 0.0; ///< m
  int counts_per_rev = 65536;
  double sync_period_ms = 10.0;
  double max_error = 0.007;  ///< m, worst-case position error
  bool sync_producer = true; ///< stationd sends SYNC (off for replay)
  /// CANopen heartbeat consumer time (CiA 301), see kHeartbeatTimeoutMaxMs.
  double heartbeat_timeout_ms = 200.0;

  bool operator==(const BalancerConfig&) const = default;
};

struct HolderConfig {
  Vec3 tip{0.0, 0.0, 0.0};
  Quat quaternion{1.0, 0.0, 0.0, 0.0}; ///< tool -> fixed when seated

  bool operator==(const HolderConfig&) const = default;
};

/// Modbus register addresses of the generic profile (wire.md §3); each may be overridden.
struct ModbusMap {
  int unit = 1;
  int coil_tool_enable = 0;
  int coil_result_ack = 1;
  int coil_fault_reset = 2;
  int discrete_base = 0; ///< READY .. ENABLED_ECHO at base + 0..5
  int hr_pset_select = 0;
  int hr_torque_target = 1; ///< two registers, high word first
  int hr_bolt_index = 3;
  int hr_watchdog = 4;
  int ir_status_word = 0;
  int ir_pset_active = 1;
  int ir_result_seq = 2; ///< two registers
  int ir_result = 4;
  int ir_torque_status = 5;
  int ir_angle_status = 6;
  int ir_final_torque = 7; ///< two registers
  int ir_final_angle = 9;  ///< two registers
  int ir_result_pset = 11;
  int ir_error_code = 12;

  bool operator==(const ModbusMap&) const = default;
};

/// Link-level acknowledgement (MID 9997/9998): as MID 0002 rev 6 reports it, always, never.
enum class LinkAcks { Auto, On, Off };

/// [tool.openprotocol]: how the Open Protocol client talks (open-protocol.md); used only with
/// `controller = "openprotocol://HOST[:PORT]"`.
struct OpenProtocolConfig {
  int result_revision = 1;    ///< MID 0061 revision asked with MID 0060: 1 or 2
  double keep_alive_s = 10.0; ///< MID 9999 after this long silent; the controller drops at 15 s
  LinkAcks link_acks = LinkAcks::Auto;
  int station_id = 0; ///< header bytes 13–14; 0 = spaces (the controller's default)
  int spindle_id = 0; ///< header bytes 15–16; 0 = spaces

  bool operator==(const OpenProtocolConfig&) const = default;
};

const char* to_string(LinkAcks acks);

struct ToolConfig {
  Vec3 tip_offset{0.165, 0.0, 0.0}; ///< m, tool frame, tracked point -> tip (L)
  std::string controller = "tcp://127.0.0.1:1502";
  std::optional<HolderConfig> holder;
  ModbusMap modbus;
  OpenProtocolConfig open_protocol;

  bool operator==(const ToolConfig&) const = default;
};

enum class ToleranceShape { Sphere, Cylinder };

struct Tolerance {
  ToleranceShape shape = ToleranceShape::Sphere;
  double radius = 0.012;    ///< m
  double half_length = 0.0; ///< m, cylinder only: along the bolt axis
  double angle_deg = 10.0;  ///< tool axis vs bolt axis

  bool operator==(const Tolerance&) const = default;
};

struct Bolt {
  std::string id;
  Vec3 position{0.0, 0.0, 0.0}; ///< m, fixed frame
  Vec3 axis{0.0, 0.0, 1.0};     ///< unit, fixed frame: the tool z-axis at this bolt
  double torque_nm = 0.0;
  int pset = 0;
  Tolerance tolerance;
  /// Pixel position (x right, y down) of the bolt on the [hmi] image, if the page draws one.
  std::optional<std::array<double, 2>> image_xy;

  bool operator==(const Bolt&) const = default;
};

/// [tracker]: which tracker stationd runs and its main settings.
struct TrackerConfig {
  std::string name = "kfpf";     ///< one of fusion::tracker_names(): imu-mag, kf-fuzzy, kfpf, ekf
  int particles = 20;            ///< KF-PF only
  bool use_magnetometer = false; ///< needs packet "CB"
  std::uint64_t seed = 1;        ///< the trackers are deterministic per seed

  bool operator==(const TrackerConfig&) const = default;
};

/// [interlock]: timing and retry policy (architecture.md, "The interlock policy").
struct InterlockConfig {
  double imu_stale_ms = 70.0; // a loaded 2-core PC delivered pty bytes up to 57 ms late (issue 12)
  double balancer_stale_ms = 100.0;
  double tool_stale_ms = 500.0;
  int nok_retries = 2; ///< NOK retries before an alarm
  /// After a NOK: the tool controller's rework (loosen) Pset, selected at the same bolt so
  /// the joint is loosened there before the retry; 0: none, the tip must leave the bolt.
  int rework_pset = 0;
  bool resume_open_cycle = true; ///< after a restart: resume (true) or restart the cycle
  double watchdog_period_ms = 100.0;
  /// Enable hysteresis: once enabled at the due bolt, the tool stays enabled out to this
  /// multiple of the bolt's tolerance (radius, half-length), or inside that for
  /// enable_exit_dwell_ms outside the tolerance proper.
  double enable_exit_factor = 1.5;
  double enable_exit_dwell_ms = 100.0;
  /// Good Modbus exchanges in a row that clear a Modbus (timeout, link) error by themselves.
  int modbus_clear_exchanges = 10;

  bool operator==(const InterlockConfig&) const = default;
};

/// [plant]: results to the plant's MQTT broker (controller/plant). Absent: nothing is
/// published and the journal keeps no outbox.
struct PlantConfig {
  std::string mqtt;          ///< "mqtt://HOST[:PORT]" (1883) or "mqtts://HOST[:PORT]" (8883)
  std::string client_id;     ///< default "fastrack-<station name>"
  std::string username;      ///< empty: none
  std::string password_file; ///< first line is the password; relative to the station file
  std::string topic_prefix;  ///< default "fastrack/<station name>"
  int qos = 1;               ///< 0..2; 1: a row leaves the outbox on the broker's PUBACK
  std::string ca_file;       ///< mqtts only (required there)
  std::string cert_file;     ///< mqtts only: client certificate (with key_file)
  std::string key_file;
  int outbox_warning = 10000; ///< unsent rows at which stationd warns (the outbox is unbounded)

  bool operator==(const PlantConfig&) const = default;
};

/// [hmi]: the operator's web screen served by stationd (controller/hmi). No [hmi], no server.
struct HmiConfig {
  std::string listen = "127.0.0.1:8080"; ///< HOST:PORT, a numeric IPv4 or IPv6 address
  /// Serving the page on an address other than loopback is an explicit choice.
  bool allow_remote = false;
  /// Part image (PNG, JPEG or SVG), relative to the station file; empty: the page draws
  /// the part from the bolts' positions and axes. Needs [[bolt]] image_xy on every bolt.
  std::string image;
  /// `fastrack hash-pin` output ("pbkdf2-sha256$ITERATIONS$SALT$HASH", hex); empty: no
  /// supervisor actions (reset, abort, skip, teach-in) from the page.
  std::string supervisor_pin_hash;
  /// Page origins allowed besides the one the page is served from ("http://HOST:PORT").
  std::vector<std::string> origins;

  bool operator==(const HmiConfig&) const = default;
};

struct Station {
  std::filesystem::path source; ///< the file it was loaded from
  std::string name;
  double gravity = 9.8036; ///< m/s², local gravity
  /// SCHED_FIFO priority of stationd's event loop (1..99); 0: normal scheduling.
  int realtime_priority = 20;
  ImuConfig imu;
  CalibrationConfig calibration;
  BalancerConfig balancer;
  ToolConfig tool;
  TrackerConfig tracker;
  InterlockConfig interlock;
  std::optional<PlantConfig> plant;
  std::vector<Bolt> bolts;
  std::vector<std::string> sequence; ///< bolt ids in fastening order
  std::optional<HmiConfig> hmi;

  /// Index into bolts of the bolt with this id, or -1.
  int bolt_index(const std::string& id) const;
  /// The sequence as indices into bolts.
  std::vector<int> sequence_indices() const;

  /// Compares every field, `source` included.
  bool operator==(const Station&) const = default;
};

/// Loads and validates a station file; throws ConfigError naming file, line and key.
Station load_station(const std::filesystem::path& file);
/// The same from text already in memory; `name` is used in error messages.
Station parse_station(std::string_view text, const std::string& name);

/// The station as a complete TOML station file (every section, every key);
/// parse_station() of the result gives the same Station (but for `source`).
/// Comments of the file it was loaded from are not kept.
std::string format_station(const Station& station);

/// `text` (a valid station file named `name`) with only its [calibration]
/// table replaced by `calibration` (appended when there is none); every other
/// line, comments included, stays as it was. Throws ConfigError.
std::string update_calibration_text(std::string_view text, const std::string& name,
                                    const CalibrationConfig& calibration);
/// update_calibration_text() applied to a file in place (written to a
/// temporary file next to it, then renamed). Throws ConfigError.
void update_calibration_section(const std::filesystem::path& file,
                                const CalibrationConfig& calibration);

} // namespace fastrack::config

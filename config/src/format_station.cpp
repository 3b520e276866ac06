// format_station(): a Station as a complete station file, every section and
// key written out so a session's station.toml says exactly what was used.
#include "modbus_fields.hpp"
#include "toml_writer.hpp"

#include <utility>

namespace fastrack::config {

namespace {

using detail::toml_float;
using detail::toml_floats;
using detail::toml_hex;
using detail::toml_string;

std::string toml_bool(bool value) {
  return value ? "true" : "false";
}

void write_header(std::string& out, const Station& station) {
  out += "# fastrack station file (wire.md §5), written by format_station()\n";
  out += "[station]\n";
  out += "name = " + toml_string(station.name) + "\n";
  out += "gravity = " + toml_float(station.gravity) + "  # m/s²\n";
  out += "realtime_priority = " + std::to_string(station.realtime_priority) + "\n\n";

  const ImuConfig& imu = station.imu;
  out += "[imu]\n";
  out += "port = " + toml_string(imu.port) + "\n";
  out += "baud = " + std::to_string(imu.baud) + "\n";
  out += "packet = " + toml_string(imu.packet) + "\n";
  out += "rate_hz = " + toml_float(imu.rate_hz) + "\n";
  out += "gyro_range_dps = " + toml_float(imu.gyro_range_dps) + "  # gyro full scale\n";
  out += "mounting = " + toml_floats(imu.mounting) + "  # IMU frame -> tool frame, w x y z\n";
  out += "lever_arm = " + toml_floats(imu.lever_arm) + "  # m, tool frame\n\n";

  out += detail::calibration_section(station.calibration, "\n") + "\n";
}

void write_balancer(std::string& out, const BalancerConfig& balancer) {
  out += "[balancer]\n";
  out += "can = " + toml_string(balancer.can) + "\n";
  out += "nodes = { length = " + toml_hex(balancer.node_length) +
         ", alpha = " + toml_hex(balancer.node_alpha) + ", beta = " + toml_hex(balancer.node_beta) +
         " }\n";
  out += "pivot = " + toml_floats(balancer.pivot) + "  # m, fixed frame\n";
  out += "length_offset = " + toml_float(balancer.length_offset) + "  # m\n";
  out += "counts_per_rev = " + std::to_string(balancer.counts_per_rev) + "\n";
  out += "sync_period_ms = " + toml_float(balancer.sync_period_ms) + "\n";
  out += "max_error = " + toml_float(balancer.max_error) + "  # m\n";
  out += "sync_producer = " + toml_bool(balancer.sync_producer) + "\n";
  out += "heartbeat_timeout_ms = " + toml_float(balancer.heartbeat_timeout_ms) + "\n\n";
}

void write_tool(std::string& out, const ToolConfig& tool) {
  out += "[tool]\n";
  out += "tip_offset = " + toml_floats(tool.tip_offset) + "  # m, tool frame (L)\n";
  out += "controller = " + toml_string(tool.controller) + "\n";
  if (tool.holder) {
    out += "holder = { tip = " + toml_floats(tool.holder->tip) +
           ", quaternion = " + toml_floats(tool.holder->quaternion) + " }\n";
  }
  out += "\n[tool.modbus]\n";
  for (const detail::ModbusField& field : detail::kModbusFields) {
    out += std::string(field.name) + " = " + std::to_string(tool.modbus.*field.member) + "\n";
  }
  const OpenProtocolConfig& op = tool.open_protocol;
  out += "\n[tool.openprotocol]\n";
  out += "result_revision = " + std::to_string(op.result_revision) + "  # MID 0061 revision\n";
  out += "keep_alive_s = " + toml_float(op.keep_alive_s) + "\n";
  out += "link_acks = " + toml_string(to_string(op.link_acks)) + "  # auto, on, off\n";
  out += "station_id = " + std::to_string(op.station_id) + "  # 0: header spaces\n";
  out += "spindle_id = " + std::to_string(op.spindle_id) + "\n";
  out += "\n";
}

void write_tuning(std::string& out, const TrackerConfig& tracker,
                  const InterlockConfig& interlock) {
  out += "[tracker]\n";
  out += "name = " + toml_string(tracker.name) + "\n";
  out += "particles = " + std::to_string(tracker.particles) + "\n";
  out += "use_magnetometer = " + toml_bool(tracker.use_magnetometer) + "\n";
  // TOML integers are signed 64-bit; larger seeds cannot be written.
  out += "seed = " + std::to_string(tracker.seed) + "\n\n";

  out += "[interlock]\n";
  out += "imu_stale_ms = " + toml_float(interlock.imu_stale_ms) + "\n";
  out += "balancer_stale_ms = " + toml_float(interlock.balancer_stale_ms) + "\n";
  out += "tool_stale_ms = " + toml_float(interlock.tool_stale_ms) + "\n";
  out += "nok_retries = " + std::to_string(interlock.nok_retries) + "\n";
  out += "rework_pset = " + std::to_string(interlock.rework_pset) + "\n";
  out += "resume_open_cycle = " + toml_bool(interlock.resume_open_cycle) + "\n";
  out += "watchdog_period_ms = " + toml_float(interlock.watchdog_period_ms) + "\n";
  out += "enable_exit_factor = " + toml_float(interlock.enable_exit_factor) + "\n";
  out += "enable_exit_dwell_ms = " + toml_float(interlock.enable_exit_dwell_ms) + "\n";
  out += "modbus_clear_exchanges = " + std::to_string(interlock.modbus_clear_exchanges) + "\n";
}

void write_plant(std::string& out, const PlantConfig& plant) {
  out += "\n[plant]\n";
  out += "mqtt = " + toml_string(plant.mqtt) + "\n";
  out += "client_id = " + toml_string(plant.client_id) + "\n";
  if (!plant.username.empty()) {
    out += "username = " + toml_string(plant.username) + "\n";
  }
  if (!plant.password_file.empty()) {
    out += "password_file = " + toml_string(plant.password_file) + "\n";
  }
  out += "topic_prefix = " + toml_string(plant.topic_prefix) + "\n";
  out += "qos = " + std::to_string(plant.qos) + "\n";
  for (const auto& [key, value] :
       {std::pair{"ca_file", &plant.ca_file}, std::pair{"cert_file", &plant.cert_file},
        std::pair{"key_file", &plant.key_file}}) {
    if (!value->empty()) {
      out += std::string(key) + " = " + toml_string(*value) + "\n";
    }
  }
  out += "outbox_warning = " + std::to_string(plant.outbox_warning) + "  # unsent rows\n";
}

void write_bolt(std::string& out, const Bolt& bolt) {
  out += "\n[[bolt]]\n";
  out += "id = " + toml_string(bolt.id) + "\n";
  out += "position = " + toml_floats(bolt.position) + "\n";
  out += "axis = " + toml_floats(bolt.axis) + "\n";
  out += "torque_nm = " + toml_float(bolt.torque_nm) + "\n";
  out += "pset = " + std::to_string(bolt.pset) + "\n";
  const Tolerance& t = bolt.tolerance;
  if (t.shape == ToleranceShape::Cylinder) {
    out += "tolerance = { shape = \"cylinder\", radius = " + toml_float(t.radius) +
           ", half_length = " + toml_float(t.half_length) +
           ", angle_deg = " + toml_float(t.angle_deg) + " }\n";
  } else {
    out += "tolerance = { radius = " + toml_float(t.radius) +
           ", angle_deg = " + toml_float(t.angle_deg) + " }\n";
  }
  if (bolt.image_xy) {
    out += "image_xy = " + toml_floats(*bolt.image_xy) + "  # px on the [hmi] image\n";
  }
}

void write_hmi(std::string& out, const HmiConfig& hmi) {
  out += "\n[hmi]\n";
  out += "listen = " + toml_string(hmi.listen) + "\n";
  out += "allow_remote = " + toml_bool(hmi.allow_remote) + "\n";
  if (!hmi.image.empty()) {
    out += "image = " + toml_string(hmi.image) + "\n";
  }
  if (!hmi.supervisor_pin_hash.empty()) {
    out += "supervisor_pin_hash = " + toml_string(hmi.supervisor_pin_hash) + "\n";
  }
  if (!hmi.origins.empty()) {
    out += "origins = [";
    for (std::size_t i = 0; i < hmi.origins.size(); ++i) {
      out += (i == 0 ? "" : ", ") + toml_string(hmi.origins[i]);
    }
    out += "]\n";
  }
}

} // namespace

std::string format_station(const Station& station) {
  std::string out;
  write_header(out, station);
  write_balancer(out, station.balancer);
  write_tool(out, station.tool);
  write_tuning(out, station.tracker, station.interlock);
  if (station.plant) {
    write_plant(out, *station.plant);
  }
  for (const Bolt& bolt : station.bolts) {
    write_bolt(out, bolt);
  }
  if (!station.sequence.empty()) {
    out += "\n[sequence]\norder = [";
    for (std::size_t i = 0; i < station.sequence.size(); ++i) {
      out += (i == 0 ? "" : ", ") + toml_string(station.sequence[i]);
    }
    out += "]\n";
  }
  if (station.hmi) {
    write_hmi(out, *station.hmi);
  }
  return out;
}

} // namespace fastrack::config

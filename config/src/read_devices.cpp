// [imu], [balancer], [tool]: the three devices a station talks to.
#include "modbus_fields.hpp"
#include "sections.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace fastrack::config::detail {

namespace {

// termios rates (Bxxx in <termios.h>) from 1200 baud up; the 3DM-GX2 itself
// runs at 115200 by default and at higher rates when configured (wire.md §1).
constexpr std::array<int, 16> kStandardBauds{1200,   1800,   2400,    4800,   9600,   19200,
                                             38400,  57600,  115200,  230400, 460800, 500000,
                                             576000, 921600, 1000000, 2000000};

bool starts_with_nonempty(const std::string& text, std::string_view prefix) {
  return text.size() > prefix.size() && text.compare(0, prefix.size(), prefix) == 0;
}

void read_modbus(SectionReader& section, ModbusMap& map) {
  for (const ModbusField& field : kModbusFields) {
    int& value = map.*field.member;
    section.get(field.name, value);
    if (field.table == ModbusTable::Unit) {
      require_range(section, field.name, value, 1, 247); // Modbus unit / slave ids
    } else {
      require_range(section, field.name, value, 0, 65536 - field.width);
    }
  }
  // Two entries of one table must not share an address; the tool controller
  // would read one value as another.
  for (std::size_t i = 0; i < kModbusFields.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const ModbusField& a = kModbusFields[i];
      const ModbusField& b = kModbusFields[j];
      const int at = map.*a.member;
      const int other = map.*b.member;
      if (a.table != b.table || a.table == ModbusTable::Unit || at >= other + b.width ||
          other >= at + a.width) {
        continue;
      }
      const bool a_given = section.has(a.name) || !section.has(b.name);
      const ModbusField& named = a_given ? a : b;
      const ModbusField& against = a_given ? b : a;
      section.fail(named.name, std::string(named.name) + " = " + std::to_string(map.*named.member) +
                                   " overlaps " + against.name + " = " +
                                   std::to_string(map.*against.member) + " (" +
                                   std::to_string(against.width) + " address(es))");
    }
  }
  section.finish();
}

void read_open_protocol(SectionReader& section, OpenProtocolConfig& op) {
  section.get("result_revision", op.result_revision);
  require_range(section, "result_revision", op.result_revision, 1, 2); // MID 0061 rev 1 and 2
  section.get("keep_alive_s", op.keep_alive_s);
  // The controller drops a link silent for 15 s (open-protocol.md, "Keep-alive").
  if (!(op.keep_alive_s > 0.0 && op.keep_alive_s < 15.0)) {
    section.fail("keep_alive_s", "expected a time in (0, 15) s: the controller drops a link "
                                 "silent for 15 s, found " +
                                     show(op.keep_alive_s));
  }
  std::string acks = to_string(op.link_acks);
  section.get("link_acks", acks);
  if (acks == "auto") {
    op.link_acks = LinkAcks::Auto;
  } else if (acks == "on") {
    op.link_acks = LinkAcks::On;
  } else if (acks == "off") {
    op.link_acks = LinkAcks::Off;
  } else {
    section.fail("link_acks", "expected \"auto\", \"on\" or \"off\", found \"" + acks + "\"");
  }
  section.get("station_id", op.station_id);
  require_range(section, "station_id", op.station_id, 0, 99); // two header digits
  section.get("spindle_id", op.spindle_id);
  require_range(section, "spindle_id", op.spindle_id, 0, 99);
  section.finish();
}

} // namespace

void read_imu(SectionReader section, ImuConfig& imu) {
  section.need("port", imu.port);
  if (imu.port.empty()) {
    section.fail("port", "expected a serial device path, found an empty string");
  }
  section.need("baud", imu.baud);
  if (std::find(kStandardBauds.begin(), kStandardBauds.end(), imu.baud) == kStandardBauds.end()) {
    section.fail("baud", "expected a standard baud rate (9600, 19200, 38400, 57600, 115200, "
                         "230400, 460800, 921600, ...), found " +
                             std::to_string(imu.baud));
  }
  section.need("packet", imu.packet);
  if (imu.packet != "CB" && imu.packet != "C2") {
    section.fail("packet",
                 "expected \"CB\" (with magnetometer) or \"C2\", found \"" + imu.packet + "\"");
  }
  section.need("rate_hz", imu.rate_hz);
  require_positive(section, "rate_hz", imu.rate_hz, "Hz");
  // wire.md §1: 0xCB is 43 bytes, 0xC2 31, each byte 10 bits on an 8N1 line.
  const double packet_bytes = imu.packet == "CB" ? 43.0 : 31.0;
  const double needed = imu.rate_hz * packet_bytes * 10.0;
  if (needed > static_cast<double>(imu.baud)) {
    section.fail("rate_hz", "0x" + imu.packet + " packets at " + show(imu.rate_hz) + " Hz need " +
                                show(std::ceil(needed)) + " bit/s, more than baud = " +
                                std::to_string(imu.baud) + " carries");
  }
  section.get("gyro_range_dps", imu.gyro_range_dps);
  require_positive(section, "gyro_range_dps", imu.gyro_range_dps, "°/s");
  section.need("mounting", imu.mounting);
  require_unit_quaternion(section, "mounting", imu.mounting);
  section.get("lever_arm", imu.lever_arm);
  section.finish();
}

void read_balancer(SectionReader section, BalancerConfig& balancer) {
  section.need("can", balancer.can);
  if (!starts_with_nonempty(balancer.can, "socketcan:") &&
      !starts_with_nonempty(balancer.can, "unix:")) {
    section.fail("can",
                 "expected \"socketcan:IFACE\" or \"unix:PATH\", found \"" + balancer.can + "\"");
  }

  SectionReader nodes = section.table("nodes");
  const std::array<std::pair<const char*, int*>, 3> ids{{{"length", &balancer.node_length},
                                                         {"alpha", &balancer.node_alpha},
                                                         {"beta", &balancer.node_beta}}};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    nodes.need(ids[i].first, *ids[i].second);
    require_range(nodes, ids[i].first, *ids[i].second, 1, 127); // CANopen node ids
    for (std::size_t j = 0; j < i; ++j) {
      if (*ids[j].second == *ids[i].second) {
        nodes.fail(ids[i].first, "node id " + std::to_string(*ids[i].second) +
                                     " is already used by nodes." + ids[j].first);
      }
    }
  }
  nodes.finish();

  section.need("pivot", balancer.pivot);
  section.get("length_offset", balancer.length_offset);
  section.need("counts_per_rev", balancer.counts_per_rev);
  if (balancer.counts_per_rev <= 0) {
    section.fail("counts_per_rev",
                 "expected an integer > 0, found " + std::to_string(balancer.counts_per_rev));
  }
  section.need("sync_period_ms", balancer.sync_period_ms);
  require_positive(section, "sync_period_ms", balancer.sync_period_ms, "ms");
  section.need("max_error", balancer.max_error);
  require_positive(section, "max_error", balancer.max_error, "m");
  section.get("sync_producer", balancer.sync_producer);
  section.get("heartbeat_timeout_ms", balancer.heartbeat_timeout_ms);
  if (!(balancer.heartbeat_timeout_ms > kHeartbeatProducerMs &&
        balancer.heartbeat_timeout_ms <= kHeartbeatTimeoutMaxMs)) {
    section.fail("heartbeat_timeout_ms",
                 "expected a value in (" + show(kHeartbeatProducerMs) + ", " +
                     show(kHeartbeatTimeoutMaxMs) +
                     "] ms: longer than the encoders' heartbeat period, short enough that "
                     "the tool is off within 300 ms of the last heartbeat; found " +
                     show(balancer.heartbeat_timeout_ms));
  }
  section.finish();
}

void read_tool(SectionReader section, const PivotPlace& pivot, ToolConfig& tool) {
  section.need("tip_offset", tool.tip_offset);
  const auto& l = tool.tip_offset;
  const double length = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  if (length < 1e-3) {
    // (5-1): T = P + C·L; with L = 0 the tip is the tracked point, which no
    // nut-runner hanging at its centre of mass has.
    section.fail("tip_offset", "expected the tip at least 1 mm from the tracked point, found "
                               "|tip_offset| = " +
                                   show(length) + " m");
  }
  section.need("controller", tool.controller);
  if (!starts_with_nonempty(tool.controller, "tcp://") &&
      !starts_with_nonempty(tool.controller, "rtu:") &&
      !starts_with_nonempty(tool.controller, "openprotocol://")) {
    section.fail("controller", "expected \"tcp://HOST:PORT\", \"rtu:DEVICE?baud=..\" or "
                               "\"openprotocol://HOST[:PORT]\", found \"" +
                                   tool.controller + "\"");
  }

  if (auto holder = section.table_if("holder")) {
    HolderConfig pose;
    holder->need("tip", pose.tip);
    require_below_pivot(*holder, "tip", pose.tip, pivot, "the holder tip");
    holder->need("quaternion", pose.quaternion);
    require_unit_quaternion(*holder, "quaternion", pose.quaternion);
    holder->finish();
    tool.holder = pose;
  }

  if (auto modbus = section.table_if("modbus")) {
    read_modbus(*modbus, tool.modbus);
  }
  if (auto op = section.table_if("openprotocol")) {
    read_open_protocol(*op, tool.open_protocol);
  }
  section.finish();
}

} // namespace fastrack::config::detail

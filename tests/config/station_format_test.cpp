// format_station() writes a file that loads back as the same Station.
#include "modbus_map_fields.hpp"
#include "station_test_util.hpp"

#include <gtest/gtest.h>

namespace fastrack::config::test {
namespace {

Station reloaded(const Station& station) {
  Station again = parse_station(format_station(station), "formatted.toml");
  again.source = station.source;
  return again;
}

TEST(ConfigFormat, BundledAndBroadStationsRoundTrip) {
  std::vector<std::filesystem::path> files;
  for (const char* name :
       {"thesis_testbed.toml", "twelve_bolt.toml", "tilted_faces.toml", "vertical_face.toml"}) {
    files.push_back(stations_dir() / name);
  }
  const std::size_t bundled = files.size();
  for (const auto& entry : std::filesystem::directory_iterator(broad_dir())) {
    if (std::filesystem::exists(entry.path() / "station.toml")) {
      files.push_back(entry.path() / "station.toml");
    }
  }
  ASSERT_GT(files.size(), bundled) << "no BROAD session station in " << broad_dir();
  for (const auto& file : files) {
    const Station station = load_station(file);
    EXPECT_EQ(reloaded(station), station) << file << "\n" << format_station(station);
  }
}

/// Every field away from its default, so a field the writer forgot shows up.
Station unusual_station() {
  Station s;
  s.name = "line 3 \"left\" \\ Größe\tTab";
  s.gravity = 9.80665;
  s.imu = {"/dev/serial/by-id/usb-GX2", 921600, "C2", 200.0, 1200.0, {0.5, 0.5, 0.5, 0.5},
           {0.01, -0.02, 0.03}};
  s.calibration.accel_gain = {1.01, 0.99, 1.002};
  s.calibration.accel_bias = {0.05, -0.03, 0.1};
  s.calibration.accel_misalignment = {1, 0.01, -0.02, 0.003, 1, 0.004, -0.005, 0.006, 1};
  s.calibration.gyro_gain = {1.1, 0.9, 1.05};
  s.calibration.gyro_bias = {1e-4, -2e-5, 3.5e-6};
  s.balancer = {"unix:/run/fastrack/can.sock",
                0x21,
                0x22,
                0x7f,
                {0.1, -0.2, 2.5},
                -0.0125,
                4096,
                5.0,
                0.004,
                false,
                250.0};
  s.tool.tip_offset = {0.16, 0.0, -0.04};
  s.tool.controller = "rtu:/dev/ttyS1?baud=19200&parity=N&unit=7";
  s.tool.holder = HolderConfig{{0.3, -0.2, 0.15}, {0.0, 0.0, 0.0, 1.0}};
  int address = 100; // three apart: no two fields overlap, 32-bit ones included
  for (const auto& field : modbus_map_fields()) {
    s.tool.modbus.*field.second = address;
    address += 3;
  }
  s.tool.modbus.unit = 17;
  s.tool.open_protocol = {2, 7.5, LinkAcks::Off, 12, 3};
  s.tracker = {"ekf", 64, false, 1234567890123ULL};
  s.interlock = {40.0, 80.0, 400.0, 5, 42, false, 50.0, 1.25, 80.0, 7};
  s.realtime_priority = 0;
  s.plant = PlantConfig{"mqtts://mqtt.plant.example:8884",
                        "line4-st7",
                        "st7",
                        "/etc/fastrack/pw",
                        "plant/line4/st7",
                        2,
                        "ca.pem",
                        "st7.crt",
                        "st7.key",
                        250};
  Bolt sphere{"P-1", {-0.1, -0.3, 0.02}, {0.0, 0.0, 1.0}, 7.25, 999, {}, std::nullopt};
  sphere.tolerance = {ToleranceShape::Sphere, 0.009, 0.0, 12.5};
  Bolt cylinder{"P_2",
                {0.0, -0.45, 0.05},
                {0.0, -0.6, 0.8},
                1e3,
                0,
                {ToleranceShape::Cylinder, 0.004, 0.02, 5.0},
                std::nullopt};
  sphere.image_xy = std::array<double, 2>{412.5, 96.0};
  cylinder.image_xy = std::array<double, 2>{0.0, 1080.0};
  s.bolts = {sphere, cylinder};
  s.sequence = {"P_2", "P-1"};
  HmiConfig hmi;
  hmi.listen = "[::]:8443";
  hmi.allow_remote = true;
  hmi.image = "images/part \"7\".png";
  hmi.supervisor_pin_hash =
      "pbkdf2-sha256$200000$" + std::string(32, 'a') + "$" + std::string(64, '0');
  hmi.origins = {"http://line3-hmi:8080", "https://10.0.0.9"};
  s.hmi = hmi;
  return s;
}

TEST(ConfigFormat, EveryFieldRoundTrips) {
  const Station station = unusual_station();
  const std::string text = format_station(station);
  EXPECT_EQ(reloaded(station), station) << text;
  // the hex form is kept for node ids, as people write them
  EXPECT_NE(text.find("length = 0x21"), std::string::npos) << text;
  // writing what was read gives the same text (stable)
  EXPECT_EQ(format_station(parse_station(text, "formatted.toml")), text);
}

TEST(ConfigFormat, TrackingOnlyStationWritesNoWorkpiece) {
  Station station = unusual_station();
  station.bolts.clear();
  station.sequence.clear();
  station.tool.holder.reset();
  station.tracker.name = "kfpf";
  const std::string text = format_station(station);
  EXPECT_EQ(text.find("[[bolt]]"), std::string::npos);
  EXPECT_EQ(text.find("[sequence]"), std::string::npos);
  EXPECT_EQ(text.find("holder"), std::string::npos);
  EXPECT_EQ(reloaded(station), station);
}

TEST(ConfigFormat, PlantDefaultsFollowTheStationNameAndRoundTrip) {
  Station station = parse_station(kBaseStation, "base.toml");
  ASSERT_TRUE(station.plant);
  EXPECT_EQ(station.plant->client_id, "fastrack-base");
  EXPECT_EQ(station.plant->topic_prefix, "fastrack/base");
  EXPECT_EQ(station.plant->qos, 1);
  EXPECT_EQ(station.plant->outbox_warning, 10000);
  EXPECT_EQ(reloaded(station), station);
  station.plant.reset();
  EXPECT_EQ(format_station(station).find("[plant]"), std::string::npos);
  EXPECT_EQ(reloaded(station), station);
}

TEST(ConfigFormat, ShortestFloatsKeepEveryBit) {
  Station station = parse_station(kBaseStation, "base.toml");
  station.gravity = 9.8036000000000012; // next double above 9.8036
  station.balancer.pivot = {0.1 + 0.2, 1.0 / 3.0, 2.0000000000000004};
  station.bolts[0].position = {-0.0, 5e-324, -1e-300};
  EXPECT_EQ(reloaded(station), station);
}

} // namespace
} // namespace fastrack::config::test

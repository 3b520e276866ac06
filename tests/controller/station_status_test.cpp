#include "station_status.hpp"

#include <gtest/gtest.h>

#include <string>

namespace fastrack::controller {
namespace {

TEST(ControllerStationStatus, JsonCarriesTheEnableLatencyAndTimeScale) {
  StationStatus s;
  s.station = "thesis \"testbed\"";
  s.time_scale = 20.0;
  s.enable_latency.n = 14;
  s.enable_latency.window = 14;
  s.enable_latency.median_ms = 0.412;
  s.enable_latency.p99_ms = 1.5;
  s.enable_latency.max_ms = 2.25;
  const std::string json = to_json(s);
  EXPECT_NE(json.find("\"station\":\"thesis \\\"testbed\\\"\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"time_scale\":20,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"enable_latency_n\":14,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"enable_latency_median_ms\":0.412,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"enable_latency_p99_ms\":1.5,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"enable_latency_max_ms\":2.25,"), std::string::npos) << json;
  EXPECT_EQ(json.back(), '}');
}

TEST(ControllerStationStatus, LatencyLineNamesTheFigures) {
  LatencySummary l;
  l.n = 3;
  l.window = 3;
  l.median_ms = 0.5;
  l.p99_ms = 0.9;
  l.max_ms = 0.9;
  const std::string line = to_log_line(l);
  EXPECT_NE(line.find("n 3, median 0.500 ms, p99 0.900 ms, max 0.900 ms"), std::string::npos)
      << line;
}

} // namespace
} // namespace fastrack::controller

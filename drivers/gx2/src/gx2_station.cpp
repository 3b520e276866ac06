#include <fastrack/gx2/gx2_station.hpp>

namespace fastrack::gx2 {

Gx2DriverParams gx2_driver_params(const config::Station& station) {
  Gx2DriverParams params;
  params.port = station.imu.port;
  params.baud = station.imu.baud;
  if (station.imu.packet == "CB") {
    params.packet = AccelRateMag;
  } else if (station.imu.packet == "C2") {
    params.packet = AccelRate;
  } else {
    throw config::ConfigError(station.source.string(), 0, "imu.packet",
                              "\"" + station.imu.packet + "\" is not CB or C2");
  }
  return params;
}

} // namespace fastrack::gx2

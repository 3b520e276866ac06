// Driver parameters from a station file's [imu] section (wire.md §5).
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/gx2/gx2_driver.hpp>

namespace fastrack::gx2 {

/// port, baud and packet ("CB" or "C2") from [imu]; the timing keeps its defaults.
/// Throws config::ConfigError naming imu.packet for any other packet name.
Gx2DriverParams gx2_driver_params(const config::Station& station);

} // namespace fastrack::gx2

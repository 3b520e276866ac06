#include <fastrack/toolsim/wall_seconds.hpp>

#include <chrono>
#include <cstdio>

namespace fastrack::toolsim {

std::string wall_seconds_now() {
  return wall_seconds(std::chrono::system_clock::now());
}

std::string wall_seconds(std::chrono::system_clock::time_point at) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(at.time_since_epoch()).count();
  char t[32];
  std::snprintf(t, sizeof t, "%lld.%06lld", static_cast<long long>(us / 1000000),
                static_cast<long long>(us % 1000000));
  return t;
}

} // namespace fastrack::toolsim

// E2e teach-in through stationd (issue 14: "the same from the page"): the teach session
// replayed through the virtual devices, stationd told from its status socket to teach
// B1, B10 and B11 (the page sends the same commands), then to save. stationd runs on a
// station file in which B10 is 6 mm from where the fixture has it, the case re-teaching
// is for: the taught file has every bolt where the simulator put it, within the 3 mm and
// 2° of issue 14, and B10 where it is, not where the old file said.
#include "station_stack.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

namespace fastrack::e2e {
namespace {

double distance(const config::Vec3& a, const config::Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

double angle_deg(const config::Vec3& a, const config::Vec3& b) {
  const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double na = std::hypot(a[0], a[1], a[2]);
  const double nb = std::hypot(b[0], b[1], b[2]);
  return std::acos(std::clamp(dot / (na * nb), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

TEST(E2eTeach, StationdTeachesAMovedBoltWhereItIsNow) {
  StationStack stack("teach_three.toml", 1);
  const config::Station truth = stack.station(); // the simulator's: where the bolts are
  config::Station file = truth;
  config::Bolt& moved = file.bolts[static_cast<std::size_t>(file.bolt_index("B10"))];
  moved.position[0] += 0.006;
  stack.use_station(file);
  stack.start();
  // While the tool is still in its holder (3 s): the rest there measures the accelerometer.
  ASSERT_TRUE(testsupport::eventually(
      [&] { return stack.operator_command("teach-start B1,B10,B11"); }, std::chrono::seconds(5)))
      << "stationd's status socket never took teach-start";
  ASSERT_TRUE(stack.wait_replay(std::chrono::seconds(120))) << "the replay hangs";
  EXPECT_EQ(stack.replay_exit_code(), 0);
  ASSERT_TRUE(stack.operator_command("teach-save"));
  const auto taught_file = stack.dir() / "station.taught.toml";
  ASSERT_TRUE(testsupport::eventually([&] { return std::filesystem::exists(taught_file); },
                                      std::chrono::seconds(10)))
      << stack.stationd_text();
  EXPECT_EQ(stack.stop_stationd(), 0);
  const config::Station taught = config::load_station(taught_file);
  ASSERT_EQ(taught.bolts.size(), 3u) << stack.stationd_text();
  for (const config::Bolt& b : taught.bolts) {
    const config::Bolt& t = truth.bolts[static_cast<std::size_t>(truth.bolt_index(b.id))];
    const double mm = distance(b.position, t.position) * 1e3;
    const double deg = angle_deg(b.axis, t.axis);
    std::printf("taught %s: %.2f mm, %.2f° from the fixture\n", b.id.c_str(), mm, deg);
    EXPECT_LT(mm, 3.0) << b.id;
    EXPECT_LT(deg, 2.0) << b.id;
  }
  const config::Bolt& b10 = taught.bolts[static_cast<std::size_t>(taught.bolt_index("B10"))];
  EXPECT_GT(distance(b10.position, moved.position) * 1e3, 3.0)
      << "B10 taught where the old file had it";
}

} // namespace
} // namespace fastrack::e2e

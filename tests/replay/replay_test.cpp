// `fastrack replay` as a child process, driven like a third-party host would drive a
// 3DM-GX2 on its pty, with its CAN frames on a `fastrack vcan` bus read by the
// balancer driver; the result is checked against the session's own truth.csv.
#include "devices_testkit.hpp"

#include <fastrack/balancer/balancer_station.hpp>
#include <fastrack/fusion/types.hpp>
#include <fastrack/gx2/gx2_station.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <boost/asio/posix/stream_descriptor.hpp>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <fstream>
#include <regex>
#include <termios.h>

namespace fastrack {
namespace {

constexpr double kTrimSeconds = 8.0; ///< of session time, from the first record
constexpr double kSpeed = 10.0;

const std::filesystem::path kBroad = std::filesystem::path(FASTRACK_SHARED_DIR) / "data" / "broad" /
                                     "15_undisturbed_fast_translation_A";

/// Copies the lines of a session file whose "(seconds" prefix (or first CSV field) is
/// before `end_s`; the header row of truth.csv is kept.
void trim_copy(const std::filesystem::path& from, const std::filesystem::path& to, double end_s,
               bool csv) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (csv && first) {
      out << line << '\n';
      first = false;
      continue;
    }
    const double t = std::stod(line.substr(csv ? 0 : 1));
    if (t < end_s) {
      out << line << '\n';
    }
  }
}

std::filesystem::path trimmed_session(const std::filesystem::path& dir) {
  const auto to = dir / "session";
  std::filesystem::create_directories(to);
  std::filesystem::copy_file(kBroad / "station.toml", to / "station.toml");
  std::ifstream can(kBroad / "can.log");
  std::string first_line;
  std::getline(can, first_line);
  const double end_s = std::stod(first_line.substr(1)) + kTrimSeconds;
  trim_copy(kBroad / "imu.log", to / "imu.log", end_s, false);
  trim_copy(kBroad / "can.log", to / "can.log", end_s, false);
  trim_copy(kBroad / "truth.csv", to / "truth.csv", end_s, true);
  return to;
}

/// truth p linearly interpolated at t, when both neighbours know it.
std::optional<Eigen::Vector3d> truth_at(const std::vector<session::TruthRow>& rows, TimeNs t) {
  const auto it = std::lower_bound(rows.begin(), rows.end(), t,
                                   [](const session::TruthRow& r, TimeNs v) { return r.t < v; });
  if (it == rows.begin() || it == rows.end() || !it->position || !std::prev(it)->position) {
    return std::nullopt;
  }
  const auto& a = *std::prev(it);
  const auto& b = *it;
  const double w = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return to_eigen((1.0 - w) * *a.position + w * *b.position);
}

std::size_t count_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) {
    n += line.empty() ? 0U : 1U;
  }
  return n;
}

TEST(Replay, ThirdPartyHostGetsCleanSamplesAndTheBalancerReproducesTruth) {
  testkit::TempDir dir;
  const auto session_dir = trimmed_session(dir.path());
  const auto files = session::locate(session_dir);
  const auto station = config::load_station(files.station);
  const auto sock = dir / "can.sock";
  const auto link = dir / "imu";

  testkit::ChildProcess vcan({"vcan", "--quiet", sock.string()}, dir / "vcan.out",
                             dir / "vcan.err");
  ASSERT_TRUE(testkit::wait_for_path(sock)) << vcan.stderr_text();

  boost::asio::io_context io;
  balancer::BalancerNodeParams params = balancer::balancer_node_params(station);
  params.can = "unix:" + sock.string();
  params.sync_producer = false; // the replay's log is the SYNC producer
  std::vector<PositionSample> positions;
  balancer::BalancerNode node(
      io, params,
      {[&](const PositionSample& p) { positions.push_back(p); }, nullptr, nullptr, nullptr});
  node.start();

  testkit::ChildProcess replay({"replay", session_dir.string(), "--imu-link", link.string(),
                                "--can", "unix:" + sock.string(), "--speed",
                                std::to_string(kSpeed)},
                               dir / "replay.out", dir / "replay.err");
  ASSERT_TRUE(testkit::wait_for_path(link)) << replay.stderr_text();

  // The host: open the pty, raw, and start the device the way third-party drivers do.
  const int fd = ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  termios tio{};
  ::tcgetattr(fd, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(fd, TCSANOW, &tio);
  boost::asio::posix::stream_descriptor host(io, fd);
  const std::vector<std::uint8_t> startup{0xFA, 0x75, 0xB4, 0xE9, 0xEA,
                                          0x02, 0xC4, 0xC1, 0x29, 0xCB};
  ASSERT_EQ(::write(fd, startup.data(), startup.size()), static_cast<ssize_t>(startup.size()));

  gx2::Gx2StreamParser parser;
  std::vector<std::uint8_t> order; ///< reply headers in arrival order (first few)
  std::optional<std::uint32_t> firmware;
  std::string model;
  std::optional<std::uint8_t> echo;
  std::vector<std::uint64_t> ticks;
  gx2::TimerUnwrapper unwrapper;
  std::array<std::uint8_t, 4096> rx{};
  bool host_open = true;
  std::function<void()> read_more = [&] {
    host.async_read_some(
        boost::asio::buffer(rx), [&](const boost::system::error_code& ec, std::size_t n) {
          if (ec) {
            host_open = false; // EIO: the replay ended and closed the master
            return;
          }
          parser.feed(std::span<const std::uint8_t>(rx.data(), n), [&](const gx2::Gx2Reply& r) {
            if (order.size() < 4) {
              order.push_back(r.command);
            }
            if (r.command == gx2::FirmwareVersion) {
              firmware = gx2::decode_firmware_version(r.bytes);
            } else if (r.command == gx2::DeviceIdentifier) {
              model = gx2::decode_device_identifier(r.bytes)->text;
            } else if (r.command == gx2::ContinuousMode) {
              echo = gx2::decode_continuous_echo(r.bytes)->command;
            } else if (r.command == gx2::AccelRateMag) {
              ticks.push_back(unwrapper.unwrap(gx2::decode_sample(r.bytes)->timer));
            }
          });
          read_more();
        });
  };
  read_more();
  ASSERT_TRUE(testkit::run_until(
      io, [&] { return replay.poll() && !host_open; }, std::chrono::seconds(120)));
  EXPECT_EQ(replay.exit_code(), 0) << replay.stderr_text();

  // IMU: the replies in order, then clean CB packets with a monotonic unwrapped timer.
  ASSERT_GE(order.size(), 4U);
  EXPECT_EQ(order[0], gx2::FirmwareVersion);
  EXPECT_EQ(order[1], gx2::DeviceIdentifier);
  EXPECT_EQ(order[2], gx2::ContinuousMode);
  EXPECT_EQ(order[3], gx2::AccelRateMag);
  ASSERT_TRUE(firmware.has_value());
  EXPECT_EQ(model.substr(0, 7), "3DM-GX2");
  EXPECT_EQ(echo, gx2::AccelRateMag);
  EXPECT_EQ(parser.counters().checksum_errors, 0U);
  EXPECT_EQ(parser.counters().bytes_skipped, 0U);
  const std::size_t recorded = count_lines(files.imu_log); // one packet per line in BROAD
  EXPECT_GE(ticks.size(), recorded * 9 / 10) << "of " << recorded;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    ASSERT_GT(ticks[i], ticks[i - 1]) << i;
  }
  const std::string summary = replay.stdout_text();
  EXPECT_NE(summary.find("replay: " + std::to_string(ticks.size()) + " of " +
                         std::to_string(recorded) + " IMU packets sent"),
            std::string::npos)
      << summary;

  // Balancer: every recorded SYNC cycle, the same raw values, within 0.5 mm of truth.
  session::SessionPositionStream expected_stream(files.can_log, params.geometry);
  std::vector<PositionSample> expected;
  for (PositionSample p; expected_stream.next(p);) {
    expected.push_back(p);
  }
  ASSERT_EQ(positions.size(), expected.size());
  std::vector<session::TruthRow> truth;
  session::TruthReader truth_reader(*files.truth_csv);
  for (session::TruthRow row; truth_reader.next(row);) {
    truth.push_back(row);
  }
  double worst = 0.0;
  std::size_t compared = 0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    ASSERT_EQ(positions[i].raw_length, expected[i].raw_length) << i;
    ASSERT_EQ(positions[i].raw_alpha, expected[i].raw_alpha) << i;
    ASSERT_EQ(positions[i].raw_beta, expected[i].raw_beta) << i;
    if (const auto p = truth_at(truth, expected[i].t)) {
      worst = std::max(worst, (positions[i].p - *p).norm());
      ++compared;
    }
  }
  EXPECT_GE(compared, positions.size() * 9 / 10);
  EXPECT_LT(worst, 0.5e-3);
  std::cout << "replay x" << kSpeed << ": " << ticks.size() << " of " << recorded
            << " IMU packets decoded, " << parser.counters().checksum_errors << " checksum errors; "
            << positions.size() << " positions, worst " << worst * 1e3 << " mm from truth over "
            << compared << "\n";
}

TEST(Replay, TheGx2DriverStartsAndStreamsFromTheVirtualDevice) {
  testkit::TempDir dir;
  const auto session_dir = trimmed_session(dir.path());
  const auto link = dir / "imu";
  testkit::ChildProcess replay({"replay", session_dir.string(), "--imu-link", link.string(),
                                "--speed", std::to_string(kSpeed)},
                               dir / "replay.out", dir / "replay.err");
  ASSERT_TRUE(testkit::wait_for_path(link)) << replay.stderr_text();
  boost::asio::io_context io;
  gx2::Gx2DriverParams params =
      gx2::gx2_driver_params(config::load_station(session_dir / "station.toml"));
  EXPECT_EQ(params.baud, 460800); // BROAD's station file
  params.port = link.string();
  params.reply_timeout = std::chrono::milliseconds(2000);
  params.silence_timeout = std::chrono::milliseconds(20000);
  std::vector<ImuSample> samples;
  std::string identified;
  gx2::Gx2Driver driver(io, params,
                        {[&](const ImuSample& s) { samples.push_back(s); },
                         [&](const gx2::Gx2Event& e) {
                           if (e.kind == gx2::Gx2EventKind::Identified) {
                             identified = e.detail;
                           }
                         },
                         nullptr, nullptr});
  driver.start();
  ASSERT_TRUE(testkit::run_until(
      io, [&] { return replay.poll(); }, std::chrono::seconds(120)));
  EXPECT_NE(identified.find("model 3DM-GX2"), std::string::npos) << identified;
  EXPECT_GT(samples.size(), 1000U);
  EXPECT_EQ(driver.counters().parser.checksum_errors, 0U);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GT(samples[i].device_ticks, samples[i - 1].device_ticks);
    ASSERT_GE(samples[i].t, samples[i - 1].t);
  }
}

} // namespace
} // namespace fastrack

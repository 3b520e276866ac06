// The balancer error: decoded positions move by the recorded sinusoids (|e| ≤ E, to the
// encoders' resolution), every other frame stays as it was, and a dropped cycle loses
// exactly its three TPDO2.
#include "perturb_test_support.hpp"

#include <fastrack/protocol/candump.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

namespace fastrack::perturb::test {
namespace {

using testsupport::TempDir;

constexpr std::size_t kFirst = 9000; // trial 15: 9 s at rest, then 11 s moving
constexpr std::size_t kCount = 5714;

// Encoding back rounds to 1 µm of length and 1 count of each angle: 2π/65536 rad at the
// ~3 m of wire is 0.29 mm a count, half of it at most per angle.
constexpr double kResolution = 0.25e-3;

bool is_tpdo2(const std::string& line) {
  const protocol::CandumpRecord r = protocol::parse_candump_line(line);
  return r.frame.id >= 0x291 && r.frame.id <= 0x293;
}

TEST(PerturbEncoder, PositionsMoveByTheRecordedModel) {
  TempDir dir("perturb-encoder");
  cut_session(broad_15(), dir / "src", kFirst, kCount);
  PerturbOptions o = options(dir / "src", dir / "out", 5);
  o.encoder.bound_m = 0.007;
  perturb_session(o);

  const toml::table rec = read_record(dir / "out");
  const double amplitude = rec["encoder_error"]["amplitude_m"].value_or(0.0);
  const Eigen::Vector3d rate = vec3(rec["encoder_error"]["rate_rad_s"]);
  const Eigen::Vector3d phase = vec3(rec["encoder_error"]["phase_rad"]);
  const TimeNs origin = rec["encoder_error"]["time_origin_ns"].value_or(TimeNs{0});
  EXPECT_NEAR(amplitude, 0.007 / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(rate, Eigen::Vector3d(0.1, 0.15, 0.3));
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(phase[k], 0.0);
    EXPECT_LT(phase[k], 2.0 * std::numbers::pi);
  }

  const std::vector<PositionSample> before = positions(dir / "src");
  const std::vector<PositionSample> after = positions(dir / "out");
  ASSERT_EQ(before.size(), after.size());
  ASSERT_GT(before.size(), 1900U); // 100 Hz for 20 s
  EXPECT_EQ(origin, before.front().t);
  double largest = 0.0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    ASSERT_EQ(after[i].t, before[i].t);
    const Eigen::Vector3d d = to_eigen(after[i].p) - to_eigen(before[i].p);
    const double t = static_cast<double>(after[i].t - origin) * 1e-9;
    Eigen::Vector3d model;
    for (int k = 0; k < 3; ++k) {
      model[k] = amplitude * std::sin(rate[k] * t + phase[k]);
    }
    EXPECT_LE(d.norm(), 0.007 + kResolution) << "cycle " << i;
    EXPECT_LE((d - model).norm(), kResolution) << "cycle " << i << " at " << t << " s";
    largest = std::max(largest, d.norm());
  }
  // Over 20 s the 0.3 rad/s axis runs a whole period: the error reaches E/√3 at least.
  EXPECT_GT(largest, 0.0035);

  // Nothing else changes: same lines, the TPDO2 values apart.
  const std::vector<std::string> a = read_lines(dir / "src/can.log");
  const std::vector<std::string> b = read_lines(dir / "out/can.log");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!is_tpdo2(a[i])) {
      EXPECT_EQ(a[i], b[i]) << "line " << i + 1;
    } else {
      EXPECT_EQ(a[i].substr(0, 29), b[i].substr(0, 29)) << "line " << i + 1; // time, iface, id
    }
  }
  for (const char* f : {"imu.log", "truth.csv", "station.toml"}) {
    EXPECT_TRUE(read_file(dir / "src" / f) == read_file(dir / "out" / f)) << f;
  }
}

TEST(PerturbEncoder, DropoutRemovesWholeTriples) {
  TempDir dir("perturb-dropout");
  cut_session(broad_15(), dir / "src", kFirst, kCount);
  PerturbOptions o = options(dir / "src", dir / "out", 9);
  o.dropout_probability = 0.05;
  const PerturbationReport r = perturb_session(o);
  ASSERT_GE(r.can.dropped_syncs.size(), 40U); // ~100 expected of ~2000
  const std::set<TimeNs> dropped(r.can.dropped_syncs.begin(), r.can.dropped_syncs.end());

  const toml::table rec = read_record(dir / "out");
  const toml::array* listed = rec["encoder_dropout"]["dropped_sync_ns"].as_array();
  ASSERT_NE(listed, nullptr);
  ASSERT_EQ(listed->size(), dropped.size());
  for (const toml::node& n : *listed) {
    EXPECT_EQ(dropped.count(n.value_or(TimeNs{0})), 1U);
  }

  const std::vector<std::string> a = read_lines(dir / "src/can.log");
  const std::vector<std::string> b = read_lines(dir / "out/can.log");
  EXPECT_EQ(a.size(), b.size() + 3 * dropped.size());
  // Walk both logs: every line of the source is in the variant unless it is a TPDO2
  // answering a dropped SYNC.
  std::size_t j = 0;
  TimeNs sync = -1;
  for (const std::string& line : a) {
    const protocol::CandumpRecord rec_a = protocol::parse_candump_line(line);
    if (rec_a.frame.id == 0x080) {
      sync = rec_a.t;
    }
    if (is_tpdo2(line) && dropped.count(sync) == 1) {
      continue;
    }
    ASSERT_LT(j, b.size());
    EXPECT_EQ(line, b[j]);
    ++j;
  }
  EXPECT_EQ(j, b.size());
  const std::vector<PositionSample> before = positions(dir / "src");
  const std::vector<PositionSample> after = positions(dir / "out");
  EXPECT_EQ(after.size() + dropped.size(), before.size());
  for (const PositionSample& p : after) {
    EXPECT_EQ(dropped.count(p.t), 0U);
  }
}

} // namespace
} // namespace fastrack::perturb::test

// `fastrack simulate` end to end: determinism, every bundled scenario, the logs'
// formats (checksums, log2long, CANopen schedule), the truth's interlock labels,
// the balancer error and the motor signatures the detectors rely on.
#include "sim_test_support.hpp"

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/types.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/imu_log.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/sim/session_simulator.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

namespace fastrack::sim::test {
namespace {

const std::filesystem::path kScenarios = source_dir() / "tools/scenarios";
const char* const kFiles[] = {"station.toml", "scenario.toml", "imu.log", "can.log", "truth.csv"};

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST(SimSession, SameSeedSameBytesOtherSeedOtherSession) {
  TempDir dir;
  const auto sc = kScenarios / "operator_errors.toml";
  ASSERT_TRUE(simulate(sc, dir.path() / "a", 5, false));
  ASSERT_TRUE(simulate(sc, dir.path() / "b", 5, false));
  ASSERT_TRUE(simulate(sc, dir.path() / "c", 6, false));
  for (const char* f : kFiles) {
    const std::string a = read_file(dir.path() / "a" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == read_file(dir.path() / "b" / f)) << f << " differs for the same seed";
  }
  EXPECT_NE(read_file(dir.path() / "a/imu.log"), read_file(dir.path() / "c/imu.log"));
  EXPECT_NE(read_file(dir.path() / "a/truth.csv"), read_file(dir.path() / "c/truth.csv"));
}

struct CanStats {
  std::size_t syncs = 0;
  std::size_t incomplete_syncs = 0;
  std::map<std::uint32_t, std::vector<TimeNs>> heartbeats;
};

/// Walks can.log checking the CANopen schedule of wire.md §2.
CanStats check_can_log(const std::filesystem::path& file) {
  CanStats st;
  session::CanLogReader reader(file);
  session::CanLogRecord rec;
  std::vector<std::string> head;
  TimeNs last = 0;
  int tpdo_since_sync = -1;
  std::set<std::uint32_t> seen_nodes;
  while (reader.next(rec)) {
    EXPECT_GE(rec.t, last) << "line " << reader.line();
    last = rec.t;
    EXPECT_EQ(rec.iface, "can0");
    const auto& f = rec.frame;
    if (head.size() < 4) {
      head.push_back(std::to_string(f.id) + "#" + (f.dlc ? std::to_string(f.data[0]) : ""));
    }
    if (f.id == 0x080) {
      EXPECT_EQ(f.dlc, 0);
      if (tpdo_since_sync >= 0 && tpdo_since_sync < 3) {
        ++st.incomplete_syncs;
      }
      tpdo_since_sync = 0;
      ++st.syncs;
    } else if (f.id >= 0x291 && f.id <= 0x293) {
      EXPECT_EQ(f.dlc, 4);
      ++tpdo_since_sync;
    } else if (f.id >= 0x711 && f.id <= 0x713) {
      EXPECT_EQ(f.dlc, 1);
      if (f.data[0] == 0x05) {
        st.heartbeats[f.id].push_back(rec.t);
      }
    }
  }
  // Boot-up of the three nodes, then NMT start of all nodes.
  EXPECT_EQ(head,
            (std::vector<std::string>{std::to_string(0x711) + "#0", std::to_string(0x712) + "#0",
                                      std::to_string(0x713) + "#0", "0#1"}));
  return st;
}

TEST(SimSession, EveryBundledScenarioSimulates) {
  TempDir dir;
  for (const char* name :
       {"thesis_testbed.toml", "twelve_bolt_unknown_orientation.toml", "operator_errors.toml"}) {
    SCOPED_TRACE(name);
    const auto out = dir.path() / name;
    ASSERT_TRUE(simulate(kScenarios / name, out, 1, false));
    const LoadedSession s = load_session(out);
    ASSERT_FALSE(s.imu.empty());
    EXPECT_EQ(s.checksum_errors, 0U);
    ASSERT_EQ(s.imu.size(), s.truth.size());

    // The same bytes through the product's stream parser: every packet valid.
    {
      session::ImuLogReader reader(out / "imu.log");
      session::ImuLogChunk chunk;
      gx2::Gx2StreamParser parser;
      std::size_t n = 0;
      while (reader.next(chunk)) {
        parser.feed(chunk.bytes, [&](const gx2::Gx2Reply& r) {
          n += (r.command == gx2::AccelRateMag) ? 1U : 0U;
        });
      }
      EXPECT_EQ(n, s.imu.size());
      EXPECT_EQ(parser.counters().checksum_errors, 0U);
      EXPECT_EQ(parser.counters().bytes_skipped, 0U);
    }

    // Sample instants every 10 ms; arrival after the wire time (43 bytes at 115200).
    const TimeNs wire = gx2::wire_time_ns(43, 115200);
    int wraps = 0;
    for (std::size_t k = 0; k < s.imu.size(); ++k) {
      EXPECT_GE(s.imu[k].arrival_ns, s.truth[k].t + wire - 1000);
      EXPECT_LE(s.imu[k].arrival_ns, s.truth[k].t + wire + 1'001'000);
      if (k > 0) {
        EXPECT_EQ(s.truth[k].t - s.truth[k - 1].t, 10'000'000);
        EXPECT_EQ(static_cast<std::uint32_t>(s.imu[k].timer - s.imu[k - 1].timer), 196608U);
        wraps += s.imu[k].timer < s.imu[k - 1].timer ? 1 : 0;
      }
    }
    EXPECT_EQ(wraps, 1) << "the GX2 timer wraps inside every session";
    EXPECT_EQ(s.truth.back().state, "holder");

    // can-utils reads the log.
    std::string long_form;
    const std::string can_text = read_file(out / "can.log");
    EXPECT_EQ(run("/usr/bin/log2long < '" + (out / "can.log").string() + "'", &long_form), 0);
    EXPECT_EQ(count_lines(long_form), count_lines(can_text));
    EXPECT_NE(long_form.find("080   [0]"), std::string::npos);

    const CanStats can = check_can_log(out / "can.log");
    const double duration = static_cast<double>(s.truth.back().t - s.truth.front().t) * 1e-9;
    EXPECT_NEAR(static_cast<double>(can.syncs), duration * 100.0, 10.0);
    for (const auto& [node, times] : can.heartbeats) {
      EXPECT_NEAR(static_cast<double>(times.size()), duration * 10.0, 2.0) << node;
      for (std::size_t i = 1; i < times.size(); ++i) {
        EXPECT_EQ(times[i] - times[i - 1], 100'000'000);
      }
    }
    EXPECT_EQ(can.heartbeats.size(), 3U);
    std::map<std::string, double> time_in;
    for (const auto& row : s.truth) {
      time_in[row.state] += 0.01;
    }
    std::cout << name << ": " << duration << " s, " << s.imu.size() << " samples, " << can.syncs
              << " SYNCs, " << can.incomplete_syncs << " with a TPDO2 missing; "
              << "imu.log " << read_file(out / "imu.log").size() / 1024 << " KiB, can.log "
              << can_text.size() / 1024 << " KiB, truth.csv "
              << read_file(out / "truth.csv").size() / 1024 << " KiB; time per state:";
    for (const auto& [state, t] : time_in) {
      std::cout << " " << state << " " << t;
    }
    std::cout << "\n";
  }
}

struct Attempt {
  std::string bolt;
  bool expect = false;
  bool fastening = false;
  bool operator==(const Attempt&) const = default;
};

std::vector<Attempt> attempts_of(const std::vector<session::TruthRow>& truth) {
  std::vector<Attempt> out;
  for (const auto& row : truth) {
    if (!row.attempt) {
      EXPECT_FALSE(row.expect_enable.has_value());
      EXPECT_NE(row.state, "fastening");
      continue;
    }
    EXPECT_FALSE(row.bolt.empty());
    EXPECT_TRUE(row.expect_enable.has_value());
    if (static_cast<std::size_t>(*row.attempt) > out.size()) {
      EXPECT_EQ(static_cast<std::size_t>(*row.attempt), out.size() + 1);
      out.push_back({row.bolt, *row.expect_enable, false});
    }
    out.back().fastening |= row.state == "fastening";
  }
  return out;
}

TEST(SimSession, TruthLabelsTheInterlockDecisionOfEveryAttempt) {
  TempDir dir;
  ASSERT_TRUE(simulate(kScenarios / "operator_errors.toml", dir.path(), 3, false));
  const LoadedSession s = load_session(dir.path());
  const std::vector<Attempt> expected = {
      {"B1", true, true},   {"B1", false, false}, {"B5", false, false},
      {"B4", true, true},   {"B4", true, true},   {"B5", true, true},
      {"B7", false, false}, {"B6", true, true},   {"B8", false, false}};
  EXPECT_EQ(attempts_of(s.truth), expected);

  // At a bolt in contact the tip is on the bolt and the tool z-axis on its axis.
  const config::Station station = config::load_station(dir.path() / "station.toml");
  std::set<std::string> states;
  for (const auto& row : s.truth) {
    states.insert(row.state);
    if (row.bolt.empty()) {
      continue;
    }
    const auto& b = station.bolts[static_cast<std::size_t>(station.bolt_index(row.bolt))];
    EXPECT_LT((*row.tip - Eigen::Vector3d(b.position[0], b.position[1], b.position[2])).norm(),
              2e-6);
    const Eigen::Vector3d z = to_eigen(*row.orientation) * Eigen::Vector3d::UnitZ();
    EXPECT_LT((z - Eigen::Vector3d(b.axis[0], b.axis[1], b.axis[2])).norm(), 1e-6);
  }
  EXPECT_EQ(states, (std::set<std::string>{"holder", "moving", "stationary", "fastening", "freerun",
                                           "shaking"}));
}

TEST(SimSession, CyclesNumberAttemptsOnWithTheToolInItsHolderBetween) {
  TempDir dir;
  SimulationOptions options;
  options.scenario = kScenarios / "operator_errors.toml";
  options.out = dir.path();
  options.seed = 3;
  options.cycles = 2;
  const SimulationSummary summary = simulate_session(options);
  ASSERT_EQ(summary.cycles.size(), 2U);
  const LoadedSession s = load_session(dir.path());
  const std::vector<Attempt> one = {
      {"B1", true, true},   {"B1", false, false}, {"B5", false, false},
      {"B4", true, true},   {"B4", true, true},   {"B5", true, true},
      {"B7", false, false}, {"B6", true, true},   {"B8", false, false}};
  std::vector<Attempt> two = one;
  two.insert(two.end(), one.begin(), one.end());
  EXPECT_EQ(attempts_of(s.truth), two); // numbered 1..18, one after the other

  // From the last row of attempt 9 to the first of attempt 10 the tool goes home,
  // rests in the holder, and comes out again.
  std::size_t last9 = 0;
  std::size_t first10 = 0;
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    const auto& a = s.truth[k].attempt;
    last9 = a == 9 ? k : last9;
    first10 = a == 10 && first10 == 0 ? k : first10;
  }
  std::size_t holder_run = 0;
  std::size_t longest = 0;
  for (std::size_t k = last9; k < first10; ++k) {
    holder_run = s.truth[k].state == "holder" ? holder_run + 1 : 0;
    longest = std::max(longest, holder_run);
  }
  EXPECT_GE(longest, 490U); // holder_end_s + holder_start_s = 5 s at 100 Hz

  // attempts.csv: the same attempts, with their cycle and the contact's times.
  std::istringstream csv(read_file(dir.path() / "attempts.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "attempt,cycle,bolt,kind,expect_enable,result,t_start,t_end");
  std::map<int, std::pair<double, double>> contact; // attempt -> first, last truth t
  for (const auto& row : s.truth) {
    if (row.attempt) {
      const double t = static_cast<double>(row.t) * 1e-9;
      auto [it, fresh] = contact.try_emplace(*row.attempt, t, t);
      it->second.second = t;
    }
  }
  int n = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) {
      f.push_back(x);
    }
    ASSERT_EQ(f.size(), 8U) << line;
    const Attempt& expected = two[static_cast<std::size_t>(n)];
    ++n;
    EXPECT_EQ(std::stoi(f[0]), n);
    EXPECT_EQ(std::stoi(f[1]), n <= 9 ? 1 : 2);
    EXPECT_EQ(f[2], expected.bolt);
    EXPECT_EQ(f[4], expected.expect ? "1" : "0");
    const bool nok = n == 4 || n == 13; // the NOK at B4, each cycle
    EXPECT_EQ(f[5], expected.expect ? (nok ? "nok" : "ok") : "") << line;
    EXPECT_EQ(f[3], expected.expect ? "due"
                                    : (f[2] == "B8" ? "outside" : (n % 9 == 2 ? "done" : "ahead")))
        << line;
    EXPECT_NEAR(std::stod(f[6]), contact[n].first, 0.011) << line;
    EXPECT_NEAR(std::stod(f[7]), contact[n].second, 0.011) << line;
  }
  EXPECT_EQ(n, 18);
}

TEST(SimSession, TheSessionsScenarioIsEveryStepTakenAndReplansTheSession) {
  // Drawn steps and two cycles: the session's scenario.toml lists every step, so
  // the n-th fasten/attempt step is attempt n (with its result), and simulating
  // that file with the same seed gives the same session, byte for byte.
  TempDir dir;
  SimulationOptions drawn;
  drawn.scenario = kScenarios / "twelve_bolt_operator_errors.toml";
  drawn.out = dir.path() / "drawn";
  drawn.seed = 7;
  drawn.cycles = 2;
  const SimulationSummary a = simulate_session(drawn);
  SimulationOptions again;
  again.scenario = drawn.out / "scenario.toml";
  again.out = dir.path() / "again";
  again.seed = 7;
  const SimulationSummary b = simulate_session(again);
  EXPECT_EQ(a.attempts, b.attempts);
  ASSERT_EQ(b.cycles.size(), 2U);
  for (const char* f : {"imu.log", "can.log", "truth.csv", "attempts.csv"}) {
    EXPECT_TRUE(read_file(drawn.out / f) == read_file(again.out / f)) << f;
  }
  const Scenario steps = load_scenario(drawn.out / "scenario.toml");
  EXPECT_EQ(steps.cycles, 1);
  EXPECT_FALSE(steps.operator_errors.has_value());
  std::vector<std::string> results;
  for (const ScenarioStep& s : steps.steps) {
    if (s.action == StepAction::Fasten) {
      results.push_back(s.result_ok ? "ok" : "nok");
    } else if (s.action == StepAction::Attempt) {
      results.emplace_back();
    }
  }
  std::istringstream csv(read_file(drawn.out / "attempts.csv"));
  std::string line;
  std::getline(csv, line);
  std::size_t n = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) {
      f.push_back(x);
    }
    ASSERT_LT(n, results.size());
    EXPECT_EQ(f.size() > 5 ? f[5] : "?", results[n]) << line;
    ++n;
  }
  EXPECT_EQ(n, results.size());
  EXPECT_EQ(static_cast<int>(n), a.attempts);
}

/// Rules 5-4..5-7: ‖a‖ > 20 m/s² peaks counted on the falling edge; three within 0.1 s.
std::vector<bool> rule_5_4(const std::vector<SessionSample>& imu) {
  std::vector<bool> out(imu.size(), false);
  std::deque<std::size_t> edges;
  for (std::size_t k = 1; k < imu.size(); ++k) {
    if (imu[k - 1].accel.norm() > 20.0 && imu[k].accel.norm() <= 20.0) {
      edges.push_back(k);
    }
    while (!edges.empty() && edges.front() + 10 <= k) {
      edges.pop_front();
    }
    out[k] = edges.size() >= 3;
  }
  return out;
}

TEST(SimSession, RundownsAloneShowTheFasteningSignature) {
  TempDir dir;
  for (const char* name : {"operator_errors.toml", "thesis_testbed.toml"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(simulate(kScenarios / name, dir.path() / name, 11, false));
    const LoadedSession s = load_session(dir.path() / name);
    const std::vector<bool> detected = rule_5_4(s.imu);
    std::map<int, bool> rundown_detected;
    std::size_t false_alarms = 0;
    std::size_t mag_peaks_rundown = 0;
    std::size_t rundown_samples = 0;
    for (std::size_t k = 10; k < s.truth.size(); ++k) {
      const bool fastening = s.truth[k].state == "fastening";
      if (fastening) {
        rundown_detected[*s.truth[k].attempt] |= detected[k];
        ++rundown_samples;
        const double dm = std::abs(s.imu[k].mag.norm() - s.imu[k - 1].mag.norm());
        mag_peaks_rundown += dm > 0.02 ? 1U : 0U;
      }
      bool window_clear = true;
      for (std::size_t j = k - 10; j <= k; ++j) {
        window_clear &= s.truth[j].state != "fastening";
      }
      if (window_clear && detected[k]) {
        ++false_alarms;
      }
    }
    EXPECT_FALSE(rundown_detected.empty());
    for (const auto& [attempt, hit] : rundown_detected) {
      EXPECT_TRUE(hit) << "rundown of attempt " << attempt << " not detected by Rule 5-4";
    }
    EXPECT_EQ(false_alarms, 0U);
    // Rules 4-3..4-10: magnetic-field steps above 0.02 G, more than 3 per 0.1 s.
    EXPECT_GT(static_cast<double>(mag_peaks_rundown), 0.5 * static_cast<double>(rundown_samples));
  }
}

TEST(SimSession, GyrosClipAtTheirRangeWhenTheToolSpinsTooFast) {
  TempDir dir;
  ASSERT_TRUE(simulate(kScenarios / "operator_errors.toml", dir.path(), 2, false));
  const LoadedSession s = load_session(dir.path());
  const double limit = 300.0 * std::numbers::pi / 180.0;
  std::size_t clipped = 0;
  for (const auto& x : s.imu) {
    EXPECT_LE(x.gyro.cwiseAbs().maxCoeff(), limit + 1e-5);
    clipped += x.gyro.cwiseAbs().maxCoeff() > limit - 1e-4 ? 1U : 0U;
  }
  EXPECT_GT(clipped, 5U);
}

/// Truth tracked point at time t (linear between the 100 Hz truth rows).
Eigen::Vector3d truth_at(const std::vector<session::TruthRow>& truth, TimeNs t) {
  const auto it = std::lower_bound(truth.begin(), truth.end(), t,
                                   [](const session::TruthRow& r, TimeNs v) { return r.t < v; });
  if (it == truth.begin()) {
    return to_eigen(*it->position);
  }
  if (it == truth.end()) {
    return to_eigen(*truth.back().position);
  }
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double u = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return to_eigen((1.0 - u) * *a.position + u * *b.position);
}

struct EncoderFigures {
  double max_error = 0.0;
  std::size_t positions = 0;
  std::size_t invalid = 0;
};

EncoderFigures encoder_figures(const std::filesystem::path& dir) {
  const LoadedSession s = load_session(dir);
  const config::Station station = config::load_station(dir / "station.toml");
  session::SessionPositionStream stream(dir / "can.log", session::balancer_geometry(station));
  PositionSample p;
  EncoderFigures f;
  while (stream.next(p)) {
    if (!p.valid) {
      ++f.invalid;
      continue;
    }
    ++f.positions;
    f.max_error = std::max(f.max_error, (p.p - truth_at(s.truth, p.t)).norm());
  }
  return f;
}

TEST(SimSession, BalancerCarriesTheThesisEncoderErrorAndDropouts) {
  TempDir dir;
  // operator_errors keeps the default encoder error: the thesis' 7 mm (Fig. 6-15).
  ASSERT_TRUE(simulate(kScenarios / "operator_errors.toml", dir.path() / "real", 4, false));
  ASSERT_TRUE(simulate(kScenarios / "operator_errors.toml", dir.path() / "ideal", 4, true));
  const EncoderFigures real = encoder_figures(dir.path() / "real");
  const EncoderFigures ideal = encoder_figures(dir.path() / "ideal");
  std::cout << "balancer error: max " << real.max_error * 1e3
            << " mm (ideal: " << ideal.max_error * 1e3 << " mm) over " << real.positions
            << " positions\n";
  EXPECT_LE(real.max_error, 0.0072); // thesis Fig. 6-15: at most 7 mm (+ quantisation)
  EXPECT_GT(real.max_error, 0.003);
  EXPECT_LT(ideal.max_error, 0.0003); // angle counts: 2π/65536 at ~1.2 m of wire
  EXPECT_GT(ideal.positions, 5000U);

  const CanStats real_can = check_can_log(dir.path() / "real/can.log");
  const CanStats ideal_can = check_can_log(dir.path() / "ideal/can.log");
  EXPECT_GT(real_can.incomplete_syncs, 2U);
  EXPECT_EQ(ideal_can.incomplete_syncs, 0U);
}

} // namespace
} // namespace fastrack::sim::test

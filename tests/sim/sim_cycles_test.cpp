// Sessions of many cycles (`cycles = N`) and the drawn operator errors
// ([operator_errors]): the plan, checked against the interlock's policy.
#include <fastrack/config/station.hpp>
#include <fastrack/sim/operator_model.hpp>
#include <fastrack/sim/scenario.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>

namespace fastrack::sim {
namespace {

const std::filesystem::path kSource = FASTRACK_SOURCE_DIR;
const std::filesystem::path kScenarios = kSource / "tools/scenarios";

config::Station station_of(const Scenario& sc) {
  return config::load_station(sc.station);
}

/// The policy, written again from architecture.md: only the first bolt of the
/// sequence not yet OK in this cycle may run; OK advances, NOK keeps it due.
/// Checks every attempt of the plan against it; returns the number checked.
int check_against_policy(const config::Station& station, const PlannedSession& plan) {
  int checked = 0;
  int cycle = 0;
  std::size_t due = 0;
  int noks_in_a_row = 0;
  for (const PlannedAttempt& a : plan.attempt_list) {
    if (a.cycle != cycle) {
      EXPECT_EQ(a.cycle, cycle + 1) << "attempt " << a.attempt;
      cycle = a.cycle;
      due = 0;
      noks_in_a_row = 0;
    }
    const auto& seq = station.sequence;
    const auto at = std::find(seq.begin(), seq.end(), a.bolt);
    const bool is_due = due < seq.size() && seq[due] == a.bolt;
    EXPECT_EQ(a.expect_enable, is_due) << "attempt " << a.attempt << " at " << a.bolt;
    if (at == seq.end()) {
      EXPECT_EQ(a.kind, AttemptKind::Outside) << "attempt " << a.attempt;
    } else {
      const auto position = static_cast<std::size_t>(at - seq.begin());
      EXPECT_EQ(a.kind, position < due    ? AttemptKind::Done
                        : position == due ? AttemptKind::Due
                                          : AttemptKind::Ahead)
          << "attempt " << a.attempt;
    }
    if (is_due) {
      if (a.result_ok) {
        ++due;
        noks_in_a_row = 0;
      } else {
        ++noks_in_a_row;
        // One NOK more than the retries is the NokLimit alarm: the operator model never goes there.
        EXPECT_LE(noks_in_a_row, station.interlock.nok_retries) << "attempt " << a.attempt;
      }
    } else {
      EXPECT_FALSE(a.result_ok);
    }
    EXPECT_LT(a.t_start, a.t_end);
    ++checked;
  }
  return checked;
}

TEST(SimCycles, CyclesRepeatTheStepsWithTheToolRestingInItsHolder) {
  Scenario sc = load_scenario(kScenarios / "operator_errors.toml");
  const config::Station station = station_of(sc);
  const PlannedSession one = plan_session(station, sc, 4);
  sc.cycles = 3;
  const PlannedSession three = plan_session(station, sc, 4);

  ASSERT_EQ(one.cycles.size(), 1U);
  ASSERT_EQ(three.cycles.size(), 3U);
  EXPECT_EQ(three.attempts, 3 * one.attempts);
  EXPECT_GT(three.trajectory.duration(), 2.8 * one.trajectory.duration());
  for (std::size_t c = 0; c < 3; ++c) {
    const CycleOutcome& out = three.cycles[c];
    EXPECT_EQ(out.first_attempt, 1 + static_cast<int>(c) * one.attempts);
    EXPECT_EQ(out.attempts, one.attempts);
    EXPECT_EQ(out.fastened, one.cycles[0].fastened); // B1 B4 B5 B6, B7 left open every time
    EXPECT_EQ(out.open, std::vector<std::string>{"B7"});
  }
  // Attempts go on through the session, and each cycle's are the first cycle's.
  ASSERT_EQ(three.attempt_list.size(), static_cast<std::size_t>(three.attempts));
  for (std::size_t i = 0; i < three.attempt_list.size(); ++i) {
    const PlannedAttempt& a = three.attempt_list[i];
    const PlannedAttempt& first = one.attempt_list[i % one.attempt_list.size()];
    EXPECT_EQ(a.attempt, static_cast<int>(i) + 1);
    EXPECT_EQ(a.cycle, static_cast<int>(i / one.attempt_list.size()) + 1);
    EXPECT_EQ(a.bolt, first.bolt);
    EXPECT_EQ(a.expect_enable, first.expect_enable);
    EXPECT_EQ(a.result_ok, first.result_ok);
  }
  EXPECT_EQ(check_against_policy(station, three), three.attempts);

  // Between two cycles the tool rests in the holder at least holder_end_s + holder_start_s,
  // and no attempt is labelled there.
  const double rest = sc.op.holder_end_s + sc.op.holder_start_s;
  int rests = 0;
  double in_holder = 0.0;
  for (const TrajectoryPiece& p : three.trajectory.pieces()) {
    if (p.label.state == "holder") {
      in_holder += p.motion->duration();
      EXPECT_FALSE(p.label.attempt.has_value());
      continue;
    }
    if (in_holder >= rest - 1e-9 && p.start > 10.0) {
      ++rests;
    }
    in_holder = 0.0;
  }
  EXPECT_EQ(rests, 2);
}

TEST(SimCycles, AHomeStepInTheMiddleEndsTheCycle) {
  // Taking the tool out again starts a new cycle in the interlock: B1 is due again.
  const Scenario sc = parse_scenario(R"(station = "../../config/stations/thesis_testbed.toml"
[[step]]
action = "fasten"
bolt = "B1"
[[step]]
action = "home"
[[step]]
action = "fasten"
bolt = "B1"
[[step]]
action = "fasten"
bolt = "B4"
)",
                                     "sc.toml", kScenarios);
  const config::Station station = station_of(sc);
  const PlannedSession plan = plan_session(station, sc, 1);
  ASSERT_EQ(plan.cycles.size(), 2U);
  EXPECT_EQ(plan.cycles[0].fastened, std::vector<std::string>{"B1"});
  EXPECT_EQ(plan.cycles[0].open.size(), 4U);
  EXPECT_EQ(plan.cycles[1].fastened, (std::vector<std::string>{"B1", "B4"}));
  EXPECT_EQ(check_against_policy(station, plan), 3);
}

TEST(SimCycles, CyclesAreReadAndChecked) {
  const std::string steps = "[[step]]\naction = \"idle\"\n";
  EXPECT_EQ(parse_scenario("cycles = 24\n" + steps, "sc.toml", kScenarios).cycles, 24);
  EXPECT_EQ(parse_scenario(steps, "sc.toml", kScenarios).cycles, 1);
  for (const char* bad : {"cycles = 0\n", "cycles = 2.5\n", "cycles = \"3\"\n"}) {
    try {
      parse_scenario(bad + steps, "sc.toml", kScenarios);
      ADD_FAILURE() << "no error for " << bad;
    } catch (const config::ConfigError& e) {
      EXPECT_EQ(e.key(), "cycles") << bad;
      EXPECT_EQ(e.line(), 1) << bad;
    }
  }
}

TEST(SimOperatorErrors, RatesAreReadAndChecked) {
  const Scenario sc = parse_scenario("station = \"x.toml\"\n[operator_errors]\nretry_done = 0.2\n"
                                     "nok = 0.5\n",
                                     "sc.toml", kScenarios);
  ASSERT_TRUE(sc.operator_errors.has_value());
  EXPECT_DOUBLE_EQ(sc.operator_errors->retry_done, 0.2);
  EXPECT_DOUBLE_EQ(sc.operator_errors->nok, 0.5);
  EXPECT_DOUBLE_EQ(sc.operator_errors->skip_ahead, 0.0);
  EXPECT_TRUE(sc.steps.empty());

  const auto error = [](const std::string& text) {
    try {
      parse_scenario(text, "sc.toml", kScenarios);
    } catch (const config::ConfigError& e) {
      return std::to_string(e.line()) + ":" + e.key();
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("[operator_errors]\nshake = 1.5\n"), "2:operator_errors.shake");
  EXPECT_EQ(error("[operator_errors]\nskip = 0.1\n"), "2:operator_errors.skip");
  EXPECT_EQ(error("[operator_errors]\n[[step]]\naction = \"idle\"\n"), "2:step");
}

TEST(SimOperatorErrors, FiftySeedsGiveFiftyCyclesTheInterlockJudgesAsPlanned) {
  const Scenario sc = load_scenario(kScenarios / "twelve_bolt_operator_errors.toml");
  ASSERT_TRUE(sc.operator_errors.has_value());
  const config::Station station = station_of(sc);
  std::set<std::vector<std::string>> distinct;
  std::map<AttemptKind, int> kinds;
  int noks = 0;
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const PlannedSession plan = plan_session(station, sc, seed);
    ASSERT_EQ(plan.cycles.size(), 1U);
    EXPECT_TRUE(plan.cycles[0].open.empty()); // every cycle ends complete
    EXPECT_EQ(plan.cycles[0].fastened, station.sequence);
    checked += check_against_policy(station, plan);
    std::vector<std::string> signature;
    for (const PlannedAttempt& a : plan.attempt_list) {
      ++kinds[a.kind];
      noks += a.expect_enable && !a.result_ok ? 1 : 0;
      signature.push_back(a.bolt + (a.result_ok ? "+" : "-"));
    }
    distinct.insert(signature);
  }
  EXPECT_EQ(distinct.size(), 50U);
  EXPECT_GT(kinds[AttemptKind::Done], 10);
  EXPECT_GT(kinds[AttemptKind::Ahead], 10);
  EXPECT_GT(kinds[AttemptKind::Outside], 10);
  EXPECT_GT(noks, 10);
  EXPECT_EQ(checked, kinds[AttemptKind::Due] + kinds[AttemptKind::Done] +
                         kinds[AttemptKind::Ahead] + kinds[AttemptKind::Outside]);

  // Several cycles in one session: each draws its own steps.
  Scenario many = sc;
  many.cycles = 4;
  const PlannedSession plan = plan_session(station, many, 9);
  ASSERT_EQ(plan.cycles.size(), 4U);
  EXPECT_EQ(check_against_policy(station, plan), plan.attempts);
  std::set<int> sizes;
  for (const CycleOutcome& c : plan.cycles) {
    EXPECT_TRUE(c.open.empty());
    sizes.insert(c.attempts);
  }
  EXPECT_GT(sizes.size(), 1U);
}

TEST(SimOperatorErrors, ShakesAndFreeRunsAreDrawnToo) {
  const Scenario sc = load_scenario(kScenarios / "twelve_bolt_operator_errors.toml");
  const config::Station station = station_of(sc);
  std::map<std::string, int> states;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const PlannedSession plan = plan_session(station, sc, seed);
    for (const TrajectoryPiece& p : plan.trajectory.pieces()) {
      ++states[p.label.state];
    }
  }
  EXPECT_GT(states["shaking"], 2);
  EXPECT_GT(states["freerun"], 2);
}

} // namespace
} // namespace fastrack::sim

// E2e (a): a cycle with operator errors through the whole stack. From the virtual tool
// controller's log and the journal: every correct attempt ran with its bolt's Pset and
// torque, no out-of-sequence attempt ran, the Blocked events name the bolt the operator
// was at and the due one, and every OK fastening is in the journal. The same scenario and
// the same checks over the Modbus map and over Open Protocol; with Open Protocol every
// journalled fastening also carries the controller's tightening id, once. With a [plant]
// broker (a real mosquitto) and a subscriber: every journalled fastening reached the
// subscriber exactly once after dropping duplicates by seq, in journal order, with the
// journal's fields.
#include "station_stack.hpp"

#include <fastrack/journal/journal.hpp>
#include <fastrack/testsupport/mosquitto_broker.hpp>
#include <fastrack/testsupport/mqtt_subscriber.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

namespace fastrack::e2e {
namespace {

// The fastening messages, each seq once, in arrival order.
std::vector<JsonLine> fastening_messages(const testsupport::MqttSubscriber& sub) {
  std::vector<JsonLine> out;
  std::set<std::string> seen;
  for (const auto& m : sub.on("/fastening")) {
    JsonLine line = parse_json_line(m.payload);
    if (seen.insert(line.at("seq")).second) {
      out.push_back(std::move(line));
    }
  }
  return out;
}

void expect_published(const std::vector<journal::FasteningRecord>& journalled,
                      const std::vector<JsonLine>& got) {
  ASSERT_EQ(got.size(), journalled.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const JsonLine& m = got[i];
    const journal::FasteningRecord& f = journalled[i];
    EXPECT_EQ(m.integer("cycle"), f.cycle) << m.text;
    EXPECT_EQ(m.at("bolt"), f.bolt) << m.text;
    EXPECT_EQ(m.integer("sequence_index"), f.sequence_index) << m.text;
    EXPECT_EQ(m.integer("attempt"), f.attempt) << m.text;
    EXPECT_EQ(m.integer("pset"), f.pset) << m.text;
    EXPECT_EQ(std::lround(m.number("torque_target_nm") * 100), f.torque_target_cnm) << m.text;
    EXPECT_EQ(std::lround(m.number("final_torque_nm") * 100), f.final_torque_cnm) << m.text;
    EXPECT_EQ(std::lround(m.number("final_angle_deg") * 10), f.final_angle_ddeg) << m.text;
    EXPECT_EQ(m.at("result"), f.ok ? "OK" : "NOK") << m.text;
    EXPECT_EQ(m.number("tip_x_m"), f.tip[0]) << m.text;
    EXPECT_EQ(m.number("tip_y_m"), f.tip[1]) << m.text;
    EXPECT_EQ(m.number("tip_z_m"), f.tip[2]) << m.text;
    EXPECT_EQ(m.at("identified_by"), f.identified_by) << m.text;
    EXPECT_EQ(m.number("confidence"), f.confidence) << m.text;
    EXPECT_EQ(std::stoll(m.at("time_ns")), f.time) << m.text;
    if (i > 0) {
      EXPECT_GT(std::stoll(m.at("id")), std::stoll(got[i - 1].at("id"))) << "journal order";
    }
  }
}

void only_the_due_bolt_runs(ToolProtocol protocol) {
  StationStack stack("operator_errors.toml", 1, protocol);
  const config::Station& station = stack.station();
  testsupport::MosquittoBroker broker(stack.dir());
  config::Station with_plant = station;
  with_plant.plant = config::PlantConfig{};
  with_plant.plant->mqtt = broker.url();
  with_plant.plant->client_id = "fastrack-e2e";
  with_plant.plant->topic_prefix = "fastrack/e2e";
  stack.use_station(with_plant);
  testsupport::MqttSubscriber sub(broker.port(), "fastrack/e2e/#", "e2e-subscriber");
  ASSERT_TRUE(testsupport::eventually([&] { return sub.subscribed(); }, std::chrono::seconds(20)));
  stack.start();
  ASSERT_TRUE(stack.wait_replay(std::chrono::seconds(150)));
  EXPECT_EQ(stack.replay_exit_code(), 0);
  // Everything journalled is acknowledged before the stop (the outbox drains in ms).
  const auto outbox_empty = [&] {
    journal::Journal j(stack.journal());
    return j.outbox_depth() == 0;
  };
  EXPECT_TRUE(testsupport::eventually(outbox_empty, std::chrono::seconds(30))) << broker.log_text();
  EXPECT_EQ(stack.stop_stationd(), 0);

  const auto attempt_lines = stack.tool_events("attempt");
  const auto rundowns = stack.tool_events("rundown");
  ASSERT_EQ(attempt_lines.size(), stack.attempts().size()) << "one summary per attempt";

  // Walk the attempts in order with the due bolt as the operator's sequence moves on.
  std::size_t due = 0;
  std::size_t rundown = 0;
  std::map<std::string, std::string> ran_bolt; // the rundown's result_seq → the attempt's bolt
  std::multiset<std::pair<std::string, std::string>> blocked_expected; // (at, due)
  for (std::size_t i = 0; i < attempt_lines.size(); ++i) {
    const JsonLine& line = attempt_lines[i];
    const TruthAttempt& truth = stack.attempts()[i];
    ASSERT_EQ(line.integer("attempt"), truth.recorded.attempt);
    ASSERT_EQ(line.at("bolt"), truth.recorded.bolt);
    ASSERT_EQ(line.flag("expect_enable"), truth.recorded.expect_enable);
    const std::string due_bolt = due < station.sequence.size() ? station.sequence[due] : "";
    if (!truth.recorded.expect_enable) {
      EXPECT_FALSE(line.flag("ran")) << "out-of-sequence attempt ran: " << line.text;
      blocked_expected.insert({truth.recorded.bolt, due_bolt});
      continue;
    }
    EXPECT_EQ(truth.recorded.bolt, due_bolt);
    EXPECT_TRUE(line.flag("ran")) << "correct attempt did not run: " << line.text;
    if (!line.flag("ran")) {
      continue;
    }
    ASSERT_LT(rundown, rundowns.size());
    const JsonLine& r = rundowns[rundown++];
    const auto& bolt =
        station.bolts[static_cast<std::size_t>(station.bolt_index(truth.recorded.bolt))];
    // Modbus writes BOLT_INDEX; an Open Protocol controller knows no bolt: there the
    // journal's row with the rundown's tightening id names it (checked below).
    ran_bolt[r.at("result_seq")] = truth.recorded.bolt;
    if (protocol == ToolProtocol::Modbus) {
      const int index = r.integer("bolt_index");
      ASSERT_GE(index, 0);
      ASSERT_LT(static_cast<std::size_t>(index), station.sequence.size());
      EXPECT_EQ(station.sequence[static_cast<std::size_t>(index)], truth.recorded.bolt) << r.text;
    }
    EXPECT_EQ(r.integer("pset"), bolt.pset) << r.text;
    EXPECT_EQ(r.integer("torque_target_cnm"), static_cast<int>(std::lround(bolt.torque_nm * 100)))
        << r.text;
    EXPECT_EQ(r.at("result"), truth.recorded.ok ? "ok" : "nok") << r.text;
    if (truth.recorded.ok) {
      ++due;
    }
  }
  EXPECT_EQ(rundown, rundowns.size()) << "a rundown ran outside every attempt";
  EXPECT_FALSE(blocked_expected.empty()) << "the scenario has blocked attempts";

  // The cycle the fastenings are in: the last one started (the tool back in its holder
  // ends it, aborted: B6 and B7 are never fastened).
  journal::Journal journal(stack.journal());
  std::optional<std::int64_t> cycle;
  for (const auto& e : stack.journal_events()) {
    if (e.kind == "CycleStarted" && e.cycle) {
      cycle = e.cycle;
    }
  }
  ASSERT_TRUE(cycle) << "no cycle in the journal";
  const auto record = journal.cycle(*cycle);
  ASSERT_TRUE(record);
  EXPECT_NE(record->state, journal::CycleState::Complete) << "B6 and B7 are never fastened";
  std::multiset<std::pair<std::string, std::string>> blocked_seen;
  for (const auto& e : journal.events(*cycle)) {
    if (e.kind == "Blocked") {
      blocked_seen.insert({e.bolt_at, e.bolt_due});
    }
  }
  // One Blocked per visit at a wrong bolt (issue 12): the attempt's vibration, a bolt
  // identification or an IMU fault during it is not a second visit.
  for (const auto& pair : blocked_expected) {
    EXPECT_EQ(blocked_seen.count(pair), blocked_expected.count(pair))
        << "Blocked events with the operator at " << pair.first << " and " << pair.second << " due";
  }
  // Every rundown the controller ran is a fastening in the journal, OK ones included.
  const auto fastenings = journal.fastenings(*cycle);
  std::multiset<std::string> journalled_ok;
  for (const auto& f : fastenings) {
    if (f.ok) {
      journalled_ok.insert(f.bolt);
    }
  }
  std::multiset<std::string> ran_ok;
  for (const auto& r : rundowns) {
    if (r.at("result") == "ok") {
      ran_ok.insert(protocol == ToolProtocol::Modbus
                        ? station.sequence[static_cast<std::size_t>(r.integer("bolt_index"))]
                        : ran_bolt[r.at("result_seq")]);
    }
  }
  if (protocol == ToolProtocol::OpenProtocol) {
    for (const auto& f : fastenings) {
      ASSERT_TRUE(f.tightening_id.has_value());
      EXPECT_EQ(ran_bolt[*f.tightening_id], f.bolt)
          << "tightening " << *f.tightening_id << " ran at another bolt than journalled";
    }
  }
  EXPECT_EQ(journalled_ok, ran_ok);
  EXPECT_EQ(fastenings.size(), rundowns.size());

  // The plant got every journalled fastening, of every cycle, in journal order.
  std::vector<journal::FasteningRecord> journalled;
  std::set<std::int64_t> cycles;
  for (const auto& e : stack.journal_events()) {
    if (e.kind == "CycleStarted" && e.cycle && cycles.insert(*e.cycle).second) {
      for (auto& f : journal.fastenings(*e.cycle)) {
        journalled.push_back(std::move(f));
      }
    }
  }
  EXPECT_FALSE(journalled.empty());
  expect_published(journalled, fastening_messages(sub));
  const auto blocked = sub.on("/alarm");
  EXPECT_GE(blocked.size(), blocked_expected.size()) << "the Blocked events on .../alarm";
  EXPECT_NE(stack.stationd_text().find("plant: connected to " + broker.url()), std::string::npos);
  // One identification per rundown the controller ran (its RUNNING and result define
  // the fastening), and the IMU's rundown signature at the blocked B5 — the controller
  // reporting the tool disabled and not running — is no "fastening while disabled".
  std::size_t identified = 0;
  for (const auto& e : stack.journal_events()) {
    identified += e.kind == "BoltIdentified" ? 1U : 0U;
    EXPECT_FALSE(e.kind == "Alarm") << e.message;
  }
  EXPECT_EQ(identified, rundowns.size());
  std::printf("e2e operator_errors over %s: %zu attempts, %zu rundowns, %zu blocked pairs, "
              "%zu fastenings journalled (%zu OK)\n",
              protocol == ToolProtocol::Modbus ? "Modbus" : "Open Protocol", attempt_lines.size(),
              rundowns.size(), blocked_expected.size(), fastenings.size(), journalled_ok.size());
  // The controller's tightening id per fastening: Open Protocol's 0061, each once; none from
  // the Modbus map.
  std::set<std::string> ids;
  for (const auto& f : fastenings) {
    if (protocol == ToolProtocol::Modbus) {
      EXPECT_FALSE(f.tightening_id.has_value());
      continue;
    }
    ASSERT_TRUE(f.tightening_id.has_value()) << f.bolt << " has no tightening id";
    EXPECT_TRUE(ids.insert(*f.tightening_id).second) << "id " << *f.tightening_id << " twice";
  }
  if (protocol == ToolProtocol::OpenProtocol) {
    std::set<std::string> sent;
    for (const auto& r : stack.tool_events("op_result")) {
      sent.insert(r.at("tightening_id"));
    }
    EXPECT_EQ(ids, sent) << "every 0061 the controller sent is journalled, under its id";
  }
}

TEST(E2eOperatorErrors, OnlyTheDueBoltRunsWithItsPsetAndEveryResultIsJournalled) {
  only_the_due_bolt_runs(ToolProtocol::Modbus);
}

TEST(E2eOperatorErrors, OverOpenProtocolTheSameAndTheControllersTighteningIds) {
  only_the_due_bolt_runs(ToolProtocol::OpenProtocol);
}

} // namespace
} // namespace fastrack::e2e

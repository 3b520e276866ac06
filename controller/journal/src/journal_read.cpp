// Reading the journal back: the open cycle for recovery, and rows for tools and tests.
#include "rows.hpp"

#include <fastrack/journal/journal.hpp>

#include <algorithm>

namespace fastrack::journal {

using detail::cycle_columns;
using detail::event_columns;
using detail::fastening_columns;

std::vector<int> OpenCycle::ok_positions() const {
  std::vector<int> p;
  p.reserve(ok.size());
  for (const auto& f : ok) {
    p.push_back(f.sequence_index);
  }
  return p;
}

std::vector<int> OpenCycle::skipped_positions() const {
  // The events table names the bolt, not its position; a bolt id appears once in a
  // sequence (the station file rejects a repeat).
  std::vector<int> p;
  for (const auto& e : skipped) {
    const auto at = std::find(cycle.sequence.begin(), cycle.sequence.end(), e.bolt_due);
    if (at != cycle.sequence.end()) {
      p.push_back(static_cast<int>(at - cycle.sequence.begin()));
    }
  }
  return p;
}

int OpenCycle::resume_position() const {
  std::vector<int> positions = ok_positions();
  const std::vector<int> skips = skipped_positions();
  positions.insert(positions.end(), skips.begin(), skips.end());
  const int n = static_cast<int>(cycle.sequence.size());
  for (int i = 0; i < n; ++i) {
    if (std::find(positions.begin(), positions.end(), i) == positions.end()) {
      return i;
    }
  }
  return n;
}

std::optional<CycleRecord> Journal::cycle(std::int64_t id) const {
  Statement q(db_, ("SELECT " + cycle_columns() + " FROM cycles WHERE id = ?1").c_str(), path_);
  q.bind_int(1, id);
  if (!q.step("reading a cycle")) {
    return std::nullopt;
  }
  return detail::cycle_from(q);
}

std::optional<OpenCycle> Journal::open_cycle() const {
  std::int64_t id = 0;
  {
    Statement q(db_, "SELECT id FROM cycles WHERE state = 'open' ORDER BY id DESC LIMIT 1", path_);
    if (!q.step("looking for an open cycle")) {
      return std::nullopt;
    }
    id = q.column_int(0);
  }
  OpenCycle open;
  open.cycle = *cycle(id);
  for (auto& f : fastenings(id)) {
    if (f.ok) {
      open.ok.push_back(std::move(f));
    }
  }
  for (auto& e : events(id)) {
    if (e.kind == "BoltSkipped") {
      open.skipped.push_back(std::move(e));
    }
  }
  return open;
}

std::vector<FasteningRecord> Journal::fastenings(std::int64_t cycle) const {
  Statement q(
      db_,
      ("SELECT " + fastening_columns() + " FROM fastenings WHERE cycle = ?1 ORDER BY id").c_str(),
      path_);
  q.bind_int(1, cycle);
  std::vector<FasteningRecord> rows;
  while (q.step("reading fastenings")) {
    rows.push_back(detail::fastening_from(q));
  }
  return rows;
}

std::vector<EventRecord> Journal::events(std::optional<std::int64_t> cycle) const {
  const std::string where = cycle ? " WHERE cycle = ?1" : " WHERE cycle IS NULL";
  Statement q(db_, ("SELECT " + event_columns() + " FROM events" + where + " ORDER BY id").c_str(),
              path_);
  if (cycle) {
    q.bind_int(1, *cycle);
  }
  std::vector<EventRecord> rows;
  while (q.step("reading events")) {
    rows.push_back(detail::event_from(q));
  }
  return rows;
}

} // namespace fastrack::journal

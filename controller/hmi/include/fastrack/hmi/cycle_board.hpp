// The page's view of the cycle, kept from the interlock's events on the daemon's
// loop: per sequence position the results so far, the last result, the last blocked
// attempt and the latched alarm in words. Small and cheap: it is updated with every
// event and copied into a Snapshot a few times a second.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/hmi/snapshot.hpp>
#include <fastrack/interlock/events.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace fastrack::hmi {

class CycleBoard {
public:
  explicit CycleBoard(const config::Station& station);

  void observe(const interlock::Event& e);

  /// A result recorded before a restart (the journal's, when stationd resumes a cycle):
  /// counted as an observed one, so the page keeps its NOK counts, attempts and last
  /// result. `bolt`: the station's index of the bolt due then.
  void restore(int position, int bolt, const ResultView& result);

  /// Fills s.bolts, s.last_result, s.blocked, s.alarm_text (at `now`, host clock, ns) from
  /// what was observed and the interlock's own per-position `done` flags
  /// (Interlock::done(): 1 OK, 2 skipped), and the due position.
  void fill(Snapshot& s, std::span<const std::uint8_t> done, int due_position,
            std::int64_t now) const;

private:
  const config::Station& station_;
  std::vector<int> nok_;              ///< per position, this cycle
  std::vector<int> attempts_;         ///< per position, this cycle
  std::vector<std::uint8_t> ok_bolt_; ///< per station bolt: OK in this cycle
  ResultView last_result_;
  BlockedView blocked_;
  std::int64_t blocked_at_ = 0;
  std::string alarm_text_;
};

} // namespace fastrack::hmi

// The journal off the event loop (issue 12): one writer thread, at normal priority, owns
// the Journal's connection and runs the writes in the order they were queued. A result
// is committed (synchronous FULL) on that thread, and only then counts as recorded: the
// `committed` callback says so. A cycle's id is reserved when the cycle starts, so the
// loop knows it at once and its later rows carry it.
#pragma once

#include <fastrack/fusion/types.hpp>
#include <fastrack/journal/journal.hpp>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace fastrack::controller {

class JournalWriter {
public:
  /// Opens the journal here (throws journal::JournalError), then starts the writer.
  /// `on_error` is called on the writer thread for a write that failed.
  JournalWriter(const std::filesystem::path& path, journal::JournalOptions options,
                std::function<void(const std::string&)> on_error);
  /// Writes what is queued, then stops the thread.
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  /// Read at start-up, before any write is queued (runs on the writer, waits for it).
  std::optional<journal::OpenCycle> open_cycle();
  /// Every fastening of `cycle`, OK or not (start-up too: a resumed cycle's NOK counts).
  std::vector<journal::FasteningRecord> fastenings(std::int64_t cycle);

  /// The new cycle's id at once; the row is written (synchronous FULL) on the writer.
  /// `part_id`: the workpiece's id, if one was given.
  std::int64_t start_cycle(const std::string& station, const std::vector<std::string>& sequence,
                           TimeNs started, std::optional<std::string> part_id = {});
  /// Sets (or replaces) the part id of a cycle, in queue order.
  void set_part_id(std::int64_t cycle, const std::string& part_id);
  /// `committed` runs on the writer thread once the row is committed and synced.
  void record_fastening(const journal::FasteningRecord& fastening, std::function<void()> committed);
  void record_event(const journal::EventRecord& event);
  void end_cycle(std::int64_t cycle, TimeNs ended, journal::CycleState state);

  /// Waits until everything queued so far is written.
  void flush();
  /// Writes queued and not yet done.
  std::size_t backlog() const;

private:
  using Job = std::function<void(journal::Journal&)>;
  void submit(Job job);
  void run();

  journal::Journal journal_; ///< touched only by the writer thread once it runs
  std::function<void(const std::string&)> on_error_;
  std::int64_t next_cycle_id_ = 1;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::deque<Job> queue_;
  bool busy_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

} // namespace fastrack::controller

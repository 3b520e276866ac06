#include "journal_writer.hpp"

#include <fastrack/controller/realtime.hpp>

#include <exception>
#include <future>

namespace fastrack::controller {

JournalWriter::JournalWriter(const std::filesystem::path& path, journal::JournalOptions options,
                             std::function<void(const std::string&)> on_error)
    : journal_(path, options)
    , on_error_(std::move(on_error))
    , next_cycle_id_(journal_.last_cycle_id() + 1)
    , thread_([this] { run(); }) {}

JournalWriter::~JournalWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void JournalWriter::submit(Job job) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
}

void JournalWriter::run() {
  // Whatever the loop's thread runs at, the journal's fsyncs do not.
  normal_priority();
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) {
      break; // stopping, and everything is written
    }
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    try {
      job(journal_);
    } catch (const std::exception& e) {
      if (on_error_) {
        on_error_(e.what());
      }
    }
    lock.lock();
    busy_ = false;
    if (queue_.empty()) {
      idle_.notify_all();
    }
  }
  idle_.notify_all();
}

std::optional<journal::OpenCycle> JournalWriter::open_cycle() {
  std::promise<std::optional<journal::OpenCycle>> answer;
  auto got = answer.get_future();
  submit([&answer](journal::Journal& j) {
    try {
      answer.set_value(j.open_cycle());
    } catch (...) {
      answer.set_exception(std::current_exception());
    }
  });
  return got.get(); // rethrows the journal's error here
}

std::vector<journal::FasteningRecord> JournalWriter::fastenings(std::int64_t cycle) {
  std::promise<std::vector<journal::FasteningRecord>> answer;
  auto got = answer.get_future();
  submit([&answer, cycle](journal::Journal& j) {
    try {
      answer.set_value(j.fastenings(cycle));
    } catch (...) {
      answer.set_exception(std::current_exception());
    }
  });
  return got.get();
}

std::int64_t JournalWriter::start_cycle(const std::string& station,
                                        const std::vector<std::string>& sequence, TimeNs started,
                                        std::optional<std::string> part_id) {
  const std::int64_t id = next_cycle_id_++;
  submit([id, station, sequence, started, part = std::move(part_id)](journal::Journal& j) {
    j.start_cycle(station, sequence, started, part, id);
  });
  return id;
}

void JournalWriter::record_fastening(const journal::FasteningRecord& fastening,
                                     std::function<void()> committed) {
  submit([fastening, committed = std::move(committed)](journal::Journal& j) {
    j.record_fastening(fastening); // synchronous FULL: synced when it returns
    if (committed) {
      committed();
    }
  });
}

void JournalWriter::set_part_id(std::int64_t cycle, const std::string& part_id) {
  submit([cycle, part_id](journal::Journal& j) { j.set_part_id(cycle, part_id); });
}

void JournalWriter::record_event(const journal::EventRecord& event) {
  submit([event](journal::Journal& j) { j.record_event(event); });
}

void JournalWriter::end_cycle(std::int64_t cycle, TimeNs ended, journal::CycleState state) {
  submit([cycle, ended, state](journal::Journal& j) { j.end_cycle(cycle, ended, state); });
}

void JournalWriter::flush() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

std::size_t JournalWriter::backlog() const {
  std::lock_guard lock(mutex_);
  return queue_.size() + (busy_ ? std::size_t{1} : std::size_t{0});
}

} // namespace fastrack::controller

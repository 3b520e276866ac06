// Collects the driver's events (delivered on its thread) for a test to wait on and inspect.
#pragma once

#include <fastrack/toolctl/tool_events.hpp>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

namespace fastrack::testing {

class EventLog {
public:
  std::function<void(toolctl::ToolEvent)> handler() {
    return [this](toolctl::ToolEvent e) {
      {
        std::lock_guard lock(mutex_);
        events_.push_back(std::move(e));
      }
      changed_.notify_all();
    };
  }

  /// The first event of type T at index ≥ `from` that satisfies `match`, waiting up to
  /// `timeout`; `index` (if given) receives its position.
  template <class T>
  std::optional<T> wait_for(
      std::chrono::milliseconds timeout,
      std::function<bool(const T&)> match = [](const T&) { return true; }, std::size_t from = 0,
      std::size_t* index = nullptr) {
    std::unique_lock lock(mutex_);
    std::optional<T> found;
    changed_.wait_for(lock, timeout, [&] {
      for (std::size_t i = from; i < events_.size(); ++i) {
        if (const T* e = std::get_if<T>(&events_[i]); e != nullptr && match(*e)) {
          found = *e;
          if (index != nullptr) {
            *index = i;
          }
          return true;
        }
      }
      return false;
    });
    return found;
  }

  std::size_t size() {
    std::lock_guard lock(mutex_);
    return events_.size();
  }

  template <class T>
  std::vector<T> all() {
    std::lock_guard lock(mutex_);
    std::vector<T> out;
    for (const auto& e : events_) {
      if (const T* t = std::get_if<T>(&e)) {
        out.push_back(*t);
      }
    }
    return out;
  }

private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<toolctl::ToolEvent> events_;
};

} // namespace fastrack::testing

// The driver thread: connect, run the session, on any error report it, close, back off and
// reconnect. The caller's thread only touches the mailbox.
#include "register_link.hpp"
#include "tool_backend.hpp"
#include "tool_session.hpp"

#include <fastrack/core/host_clock.hpp>
#include <fastrack/toolctl/register_map.hpp>
#include <fastrack/toolctl/tool_controller.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>

namespace fastrack::toolctl {

ToolControllerParams params_from_station(const config::Station& station) {
  ToolControllerParams params;
  params.endpoint = station.tool.controller;
  params.map = station.tool.modbus;
  params.watchdog_period_ms = station.interlock.watchdog_period_ms;
  params.open_protocol = station.tool.open_protocol;
  return params;
}

TimeNs ToolController::now() {
  return host_clock::now();
}

ToolController::ToolController(ToolControllerParams params)
    : params_(std::move(params))
    , endpoint_(parse_endpoint(params_.endpoint)) {
  validate_map(params_.map);
  if (endpoint_.unit) {
    params_.map.unit = *endpoint_.unit;
  }
  // wire.md §3: the controller times out after 1 s; the station writes at least every 250 ms.
  if (!(params_.watchdog_period_ms > 0.0 && params_.watchdog_period_ms <= 250.0)) {
    throw std::invalid_argument("watchdog_period_ms " + std::to_string(params_.watchdog_period_ms) +
                                " must be in (0, 250]");
  }
  if (!(params_.poll_period_ms > 0.0) || !(params_.enabled_poll_period_ms > 0.0) ||
      !(params_.response_timeout_ms > 0.0) || !(params_.reconnect_min_ms > 0.0) ||
      params_.reconnect_max_ms < params_.reconnect_min_ms) {
    throw std::invalid_argument(
        "poll_period_ms, response_timeout_ms and reconnect_min_ms must be > 0, "
        "reconnect_max_ms ≥ reconnect_min_ms");
  }
  backend_ = detail::make_backend(*this);
}

ToolController::~ToolController() {
  stop();
}

void ToolController::set_event_handler(std::function<void(ToolEvent)> handler) {
  handler_ = std::move(handler);
}

void ToolController::start() {
  if (thread_.joinable()) {
    return;
  }
  {
    std::lock_guard lock(mutex_);
    stopping_ = false;
  }
  thread_ = std::thread([this] { backend_->run(); });
}

void ToolController::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  backend_->wake();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void ToolController::post(const ToolCommand& command) {
  {
    std::lock_guard lock(mutex_);
    mailbox_.command = command;
    mailbox_.posted_at = now();
    ++mailbox_.generation;
    mailbox_.disable_seen = mailbox_.disable_seen || !command.enable;
  }
  wake_.notify_all();
  backend_->wake();
}

void ToolController::select_part(std::string part_id) {
  {
    std::lock_guard lock(mutex_);
    mailbox_.part_id = std::move(part_id);
    ++mailbox_.generation;
  }
  wake_.notify_all();
  backend_->wake();
}

bool ToolController::fresh(TimeNs t, TimeNs max_age) const {
  const TimeNs good = last_good_.load();
  return link_up_.load() && good != 0 && t - good <= max_age;
}

void ToolController::emit(ToolEvent event) {
  if (!handler_) {
    return;
  }
  try {
    handler_(std::move(event));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "toolctl: event handler threw: %s\n", e.what());
  }
}

ToolController::Mailbox ToolController::take_mailbox() {
  std::lock_guard lock(mutex_);
  Mailbox taken = mailbox_;
  mailbox_.disable_seen = false;
  return taken;
}

bool ToolController::wait_until(TimeNs deadline, std::optional<std::uint64_t> seen_generation) {
  // Deadlines are on the host clock; the condition variable waits on the steady clock.
  const auto until = host_clock::to_steady(deadline);
  std::unique_lock lock(mutex_);
  wake_.wait_until(lock, until, [&] {
    return stopping_ || (seen_generation && mailbox_.generation != *seen_generation);
  });
  return stopping_;
}

void ToolController::run() {
  detail::RegisterLink link(endpoint_, params_.map.unit, params_.response_timeout_ms, last_good_);
  link.count_good_in(good_exchanges_);
  ToolSession session(*this, link);
  const auto backoff_min = static_cast<TimeNs>(params_.reconnect_min_ms * 1e6);
  const auto backoff_max = static_cast<TimeNs>(params_.reconnect_max_ms * 1e6);
  TimeNs backoff = backoff_min;
  int attempts = 0;

  auto report = [&](const detail::LinkError& e, TimeNs last_good) {
    ToolFault fault;
    fault.t = now();
    fault.last_good = last_good;
    fault.link_lost = true;
    fault.error_number = e.error_number();
    fault.what = e.what();
    fault.good_exchanges = good_exchanges_.load();
    emit(fault);
  };

  for (;;) {
    if (!link.connected()) {
      ++attempts;
      try {
        link.connect();
        session.begin(now());
        link_up_.store(true);
        emit(ToolLinkUp{now(), endpoint_.text, attempts});
        attempts = 0;
        backoff = backoff_min;
      } catch (const detail::LinkError& e) {
        const TimeNs last_good = last_good_.load();
        link.close();
        session.link_lost();
        link_up_.store(false);
        report(e, last_good);
        if (wait_until(now() + backoff, std::nullopt)) {
          break;
        }
        backoff = std::min(backoff * 2, backoff_max);
        continue;
      }
    }
    const Mailbox mailbox = take_mailbox();
    try {
      session.step(mailbox, now());
    } catch (const detail::LinkError& e) {
      const TimeNs last_good = last_good_.load();
      link.close();
      session.link_lost();
      link_up_.store(false);
      report(e, last_good);
      if (wait_until(now() + backoff, std::nullopt)) {
        break;
      }
      continue;
    }
    if (wait_until(session.next_deadline(), mailbox.generation)) {
      break;
    }
  }
  if (link.connected()) {
    try {
      session.end_safely();
    } catch (const detail::LinkError& e) {
      report(e, last_good_.load());
    }
  }
  link.close();
  link_up_.store(false);
}

} // namespace fastrack::toolctl

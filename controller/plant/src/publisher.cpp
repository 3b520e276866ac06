#include "mqtt_client.hpp"

#include <fastrack/controller/realtime.hpp>
#include <fastrack/journal/journal.hpp>
#include <fastrack/journal/outbox_reader.hpp>
#include <fastrack/plant/publisher.hpp>

#include <cerrno>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <unordered_map>

namespace fastrack::plant {

namespace {

using Clock = std::chrono::steady_clock;

struct Broker {
  bool tls = false;
  std::string host;
  int port = 1883;
};

// The URL was checked by the station loader (config/src/read_plant.cpp).
Broker broker_of(const std::string& url) {
  Broker b;
  b.tls = url.rfind("mqtts://", 0) == 0;
  std::string rest = url.substr(b.tls ? 8 : 7);
  b.port = b.tls ? 8883 : 1883;
  if (const std::size_t colon = rest.rfind(':'); colon != std::string::npos) {
    b.port = std::stoi(rest.substr(colon + 1));
    rest.resize(colon);
  }
  b.host = rest;
  return b;
}

// Files named in [plant] are relative to the station file's folder.
std::string resolve(const config::Station& station, const std::string& file) {
  const std::filesystem::path p(file);
  if (file.empty() || p.is_absolute()) {
    return file;
  }
  return (station.source.parent_path() / p).string();
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

} // namespace

Publisher::Publisher(const config::Station& station, std::filesystem::path journal, Log log,
                     PublisherTuning tuning)
    : station_(station)
    , journal_(std::move(journal))
    , log_(std::move(log))
    , tuning_(tuning) {
  if (!station_.plant) {
    throw std::invalid_argument("plant publisher: station " + station_.name +
                                " has no [plant] section");
  }
  detail::init_mosquitto();
}

Publisher::~Publisher() {
  stop();
}

void Publisher::start() {
  if (!thread_.joinable()) {
    stop_ = false;
    thread_ = std::thread([this] {
      // Off the enable path: stationd's loop may run SCHED_FIFO (fastrack/controller/realtime.hpp),
      // and a thread inherits it; the publisher must never compete with the loop or the tool
      // driver at their priority.
      controller::normal_priority();
      run();
    });
  }
}

void Publisher::stop() {
  stop_ = true;
  if (thread_.joinable()) {
    thread_.join();
  }
}

void Publisher::post_status(const PlantStatus& status) {
  std::lock_guard lock(status_mutex_);
  if (!status_ || !(*status_ == status)) {
    status_ = status;
    ++status_version_;
  }
}

PublisherCounters Publisher::counters() const {
  return {connected_.load(), depth_.load(), sent_.load()};
}

// One connection's worth of state; the outbox cursor (what is acknowledged) outlives it.
class Publisher::Session {
public:
  Session(Publisher& p, journal::OutboxReader& reader, std::int64_t acked_through)
      : p_(p)
      , reader_(reader)
      , plant_(*p.station_.plant)
      , acked_through_(acked_through)
      , sent_through_(acked_through) {
    detail::MqttClient::Handlers h;
    h.on_connect = [this](int rc) {
      if (rc == 0) {
        up_ = true;
      } else {
        refused_ = rc;
      }
    };
    h.on_disconnect = [this](int) { lost_ = true; };
    h.on_publish = [this](int mid) { acknowledged(mid); };
    client_ = std::make_unique<detail::MqttClient>(plant_.client_id, std::move(h));
  }

  /// Sets up and starts connecting; an error text if that cannot even begin.
  std::optional<std::string> begin(const Broker& broker) {
    const std::string where = plant_.mqtt;
    if (client_->set_will(status_topic(plant_.topic_prefix), offline_json(p_.station_.name),
                          plant_.qos, true) != 0) {
      return "cannot set the last will for " + where;
    }
    if (!plant_.username.empty()) {
      std::string password;
      if (!plant_.password_file.empty()) {
        const std::string file = resolve(p_.station_, plant_.password_file);
        std::ifstream in(file);
        if (!in || !std::getline(in, password)) {
          return "cannot read plant.password_file " + file + ": " +
                 (in ? "it is empty" : std::strerror(errno));
        }
        if (!password.empty() && password.back() == '\r') {
          password.pop_back();
        }
      }
      if (const int rc = client_->set_credentials(plant_.username, password); rc != 0) {
        return "cannot set the credentials: " + detail::MqttClient::error_text(rc);
      }
    }
    if (broker.tls) {
      const int rc = client_->set_tls(resolve(p_.station_, plant_.ca_file),
                                      resolve(p_.station_, plant_.cert_file),
                                      resolve(p_.station_, plant_.key_file));
      if (rc != 0) {
        return "cannot use the TLS files (plant.ca_file, cert_file, key_file): " +
               detail::MqttClient::error_text(rc);
      }
    }
    client_->set_inflight(p_.tuning_.window);
    if (const int rc = client_->connect_async(broker.host, broker.port, p_.tuning_.keepalive_s);
        rc != 0) {
      return "cannot reach the broker at " + where + ": " + detail::MqttClient::error_text(rc);
    }
    return std::nullopt;
  }

  /// One turn: network I/O, then what is due. An error text once the link is gone.
  std::optional<std::string> turn() {
    const bool busy = up_ && !buffer_.empty() && static_cast<int>(mids_.size()) < p_.tuning_.window;
    const int rc = client_->loop(busy ? 0 : 20);
    if (refused_ != 0) {
      return "the broker at " + plant_.mqtt +
             " refused the connection: " + detail::MqttClient::refusal_text(refused_) +
             (refused_ == 4 || refused_ == 5 ? " (check plant.username and plant.password_file)"
                                             : "");
    }
    if (rc != 0 || lost_) {
      const std::string why = rc != 0 ? detail::MqttClient::error_text(rc) : "disconnected";
      return (was_up_ ? "lost the broker at " : "cannot reach the broker at ") + plant_.mqtt +
             ": " + why;
    }
    if (up_ && !was_up_) {
      was_up_ = true;
      p_.connected_ = true;
      p_.log_("plant: connected to " + plant_.mqtt + " as " + plant_.client_id + ", " +
              std::to_string(reader_.depth()) + " outbox row(s) to send");
    }
    if (up_) {
      publish_status();
      fill_window();
    }
    return std::nullopt;
  }

  /// The clean stop: "offline" retained, waited for briefly, then DISCONNECT.
  void close() {
    if (!up_) {
      return;
    }
    // What is in flight gets its acknowledgement first (so its rows leave the outbox),
    // then "offline"; a second at most for both.
    const auto until = Clock::now() + std::chrono::seconds(1);
    while (!mids_.empty() && Clock::now() < until && client_->loop(20) == 0) {
    }
    int mid = 0;
    if (client_->publish(status_topic(plant_.topic_prefix), offline_json(p_.station_.name),
                         plant_.qos, true, mid) == 0) {
      status_mid_ = mid;
      while (status_mid_ != 0 && plant_.qos > 0 && Clock::now() < until && client_->loop(20) == 0) {
      }
    }
    client_->disconnect();
    client_->loop(0);
  }

  bool up() const { return up_; }
  std::int64_t acked_through() const { return acked_through_; }

private:
  void acknowledged(int mid) {
    if (mid == status_mid_) {
      status_mid_ = 0;
      return;
    }
    const auto it = mids_.find(mid);
    if (it == mids_.end()) {
      return;
    }
    in_order_[it->second] = true;
    mids_.erase(it);
    // The cursor moves over a contiguous run only: a later row acknowledged first stays
    // in the outbox until every row before it is acknowledged too.
    while (!in_order_.empty() && in_order_.begin()->second) {
      acked_through_ = in_order_.begin()->first;
      in_order_.erase(in_order_.begin());
      ++p_.sent_;
    }
  }

  void publish_status() {
    std::optional<PlantStatus> status;
    {
      std::lock_guard lock(p_.status_mutex_);
      if (p_.status_version_ == status_version_ || !p_.status_) {
        return;
      }
      status = p_.status_;
      status_version_ = p_.status_version_;
    }
    int mid = 0;
    client_->publish(status_topic(plant_.topic_prefix),
                     status_json(p_.station_.name, *status, wall_ns()), plant_.qos, true, mid);
    status_mid_ = mid;
  }

  void fill_window() {
    while (static_cast<int>(mids_.size()) < p_.tuning_.window) {
      if (buffer_.empty()) {
        if (Clock::now() < next_poll_) {
          return;
        }
        auto rows = reader_.next(sent_through_, p_.tuning_.batch);
        if (rows.empty()) {
          next_poll_ = Clock::now() + p_.tuning_.idle_poll;
          return;
        }
        buffer_.assign(std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
      }
      const journal::OutboxEntry& e = buffer_.front();
      int mid = 0;
      if (client_->publish(topic_of(plant_.topic_prefix, e.kind), message_json(e, p_.station_),
                           plant_.qos, false, mid) != 0) {
        return; // the link is going: the next loop() says so
      }
      mids_[mid] = e.seq;
      in_order_[e.seq] = false;
      sent_through_ = e.seq;
      buffer_.pop_front();
    }
  }

  Publisher& p_;
  journal::OutboxReader& reader_;
  const config::PlantConfig& plant_;
  std::unique_ptr<detail::MqttClient> client_;
  bool up_ = false;
  bool was_up_ = false;
  bool lost_ = false;
  int refused_ = 0;
  std::int64_t acked_through_;
  std::int64_t sent_through_;
  std::deque<journal::OutboxEntry> buffer_;
  std::unordered_map<int, std::int64_t> mids_; ///< in flight: mid -> seq
  std::map<std::int64_t, bool> in_order_;      ///< in flight by seq: acknowledged yet?
  int status_mid_ = 0;
  std::uint64_t status_version_ = 0;
  Clock::time_point next_poll_{};
};

void Publisher::run() {
  const config::PlantConfig& plant = *station_.plant;
  const Broker broker = broker_of(plant.mqtt);
  std::unique_ptr<journal::OutboxReader> reader;
  std::unique_ptr<Session> session;
  std::string last_problem;
  std::int64_t acked_through = 0; // the outbox cursor
  std::int64_t deleted_through = 0;
  Clock::time_point next_attempt{};
  Clock::time_point next_delete{};
  Clock::time_point next_count{};
  bool warned = false;

  const auto problem = [&](const std::string& text) {
    if (text != last_problem) { // a fault line per change, not per retry
      log_("plant: " + text + "; results wait in the outbox (" + std::to_string(depth_.load()) +
           " row(s)), retrying every " + std::to_string(tuning_.retry.count()) + " ms");
      last_problem = text;
    }
  };
  const auto drop = [&] {
    if (session) {
      acked_through = std::max(acked_through, session->acked_through());
    }
    session.reset();
    connected_ = false;
    next_attempt = Clock::now() + tuning_.retry;
  };
  const auto housekeeping = [&](bool force) {
    const auto now = Clock::now();
    if (session) {
      acked_through = std::max(acked_through, session->acked_through());
    }
    try {
      if (acked_through > deleted_through && (force || now >= next_delete)) {
        reader->remove_through(acked_through);
        deleted_through = acked_through;
        next_delete = now + tuning_.delete_every;
      }
      if (force || now >= next_count) {
        depth_ = reader->depth();
        next_count = now + std::chrono::milliseconds(500);
        if (depth_ >= plant.outbox_warning && !warned) {
          log_("plant: WARNING the outbox holds " + std::to_string(depth_.load()) +
               " unsent row(s) (plant.outbox_warning = " + std::to_string(plant.outbox_warning) +
               "): the broker at " + plant.mqtt + " has not taken them; disk is the only bound");
          warned = true;
        } else if (depth_ < plant.outbox_warning) {
          warned = false;
        }
      }
    } catch (const journal::JournalError& e) {
      problem(std::string("outbox: ") + e.what()); // a locked journal: next time
    }
  };

  while (!stop_) {
    if (!reader) {
      try {
        reader = std::make_unique<journal::OutboxReader>(journal_);
        depth_ = reader->depth();
      } catch (const std::exception& e) {
        problem(std::string("cannot open the outbox: ") + e.what());
        std::this_thread::sleep_for(tuning_.retry);
        continue;
      }
    }
    if (!session) {
      if (Clock::now() < next_attempt) {
        housekeeping(false);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      session = std::make_unique<Session>(*this, *reader, acked_through);
      if (auto error = session->begin(broker)) {
        problem(*error);
        drop();
        continue;
      }
    }
    std::optional<std::string> error;
    try {
      error = session->turn();
    } catch (const journal::JournalError& e) {
      error = std::string("outbox: ") + e.what();
    }
    if (error) {
      problem(*error);
      drop();
      continue;
    }
    if (session->up()) {
      last_problem.clear();
    }
    housekeeping(false);
  }
  if (session) {
    session->close();
  }
  if (reader) {
    housekeeping(true);
  }
  connected_ = false;
}

} // namespace fastrack::plant

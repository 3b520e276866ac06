#include "page_files.hpp"
#include "web_origin.hpp"

#include <fastrack/controller/realtime.hpp>
#include <fastrack/hmi/hmi_server.hpp>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

namespace fastrack::hmi {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

class WsSession;

std::string reply(const std::string& command, bool ok, const std::string& error) {
  return json{{"type", "reply"}, {"command", command}, {"ok", ok}, {"error", error}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string text_field(const json& m, const char* key) {
  const auto it = m.find(key);
  return it != m.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// A command line from a page: printable, one line, short (a part id from a scanner fits).
bool printable_line(const std::string& s) {
  if (s.empty() || s.size() > 96) {
    return false;
  }
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return false;
    }
  }
  return true;
}

} // namespace

struct HmiServer::Core {
  Core(HmiServerParams p, CommandHandler handler)
      : params(std::move(p))
      , on_command(std::move(handler))
      , access(params.pin_hash, params.access) {}

  HmiServerParams params;
  CommandHandler on_command;
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  AccessControl access; ///< HMI thread only
  WebOrigin origin;

  std::mutex mutex; ///< guards latest, posted, outbox (the only state two threads touch)
  std::optional<Snapshot> latest;
  bool posted = false;
  std::vector<std::string> outbox;

  std::vector<std::weak_ptr<WsSession>> sessions; ///< HMI thread only
  std::shared_ptr<const std::string> last_state;  ///< HMI thread only
  std::shared_ptr<const std::string> layout;
  std::atomic<std::size_t> client_count{0};
  std::uint16_t bound_port = 0;

  void accept();
  void flush();
  void shutdown();
};

namespace {

class WsSession : public std::enable_shared_from_this<WsSession> {
public:
  WsSession(tcp::socket&& socket, HmiServer::Core& core)
      : ws_(std::move(socket))
      , core_(core) {}

  void run(http::request<http::string_body> request) {
    request_ = std::move(request);
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = std::chrono::seconds(20); // a page gone without a close
    timeouts.keep_alive_pings = true;
    ws_.set_option(timeouts);
    ws_.read_message_max(8192);
    ws_.async_accept(request_,
                     [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void send(std::shared_ptr<const std::string> text) {
    queue_.push_back(std::move(text));
    pump();
  }
  /// Latest wins: a state not yet written is replaced by the newer one.
  void send_state(std::shared_ptr<const std::string> text) {
    state_ = std::move(text);
    pump();
  }
  void abort() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

private:
  void on_accept(beast::error_code ec) {
    if (ec) {
      return;
    }
    open_ = true;
    core_.sessions.push_back(weak_from_this());
    ++core_.client_count;
    token_ = core_.access.open_session(Clock::now());
    send(std::make_shared<const std::string>(
        json{{"type", "hello"}, {"token", token_}, {"role", "operator"}}.dump()));
    send(core_.layout);
    if (core_.last_state) {
      send_state(core_.last_state);
    }
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed();
        return;
      }
      const std::string text = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      self->handle(text);
      self->read();
    });
  }

  void closed() {
    if (open_) {
      open_ = false;
      --core_.client_count;
      core_.access.close_session(token_);
    }
  }

  void handle(const std::string& text) {
    const json m = json::parse(text, nullptr, false);
    if (!m.is_object()) {
      send_text(reply("", false, "not a JSON object"));
      return;
    }
    const std::string type = text_field(m, "type");
    const std::string command = text_field(m, "command");
    if (text_field(m, "token") != token_) {
      send_text(reply(command, false, "session token missing or wrong: reload the page"));
      return;
    }
    const auto now = Clock::now();
    if (type == "login") {
      const LoginOutcome out =
          core_.access.login(token_, text_field(m, "name"), text_field(m, "pin"), now);
      send_text(json{{"type", "login"},
                     {"ok", out.ok},
                     {"error", out.error},
                     {"retry_after_s", out.retry_after_s},
                     {"role", out.ok ? "supervisor" : "operator"},
                     {"who", core_.access.who(token_)}}
                    .dump(-1, ' ', false, json::error_handler_t::replace));
      return;
    }
    if (type == "logout") {
      core_.access.logout(token_);
      send_text(json{{"type", "login"}, {"ok", true}, {"role", "operator"}, {"who", ""}}.dump());
      return;
    }
    if (type != "command") {
      send_text(reply(command, false, "unknown message type \"" + type.substr(0, 20) + "\""));
      return;
    }
    if (!printable_line(command)) {
      send_text(reply("", false, "a command is one printable line of at most 96 characters"));
      return;
    }
    if (const auto refused = core_.access.refuse(token_, command, now)) {
      send_text(reply(command, false, *refused));
      return;
    }
    core_.on_command(HmiCommand{command, core_.access.who(token_)});
    send_text(reply(command, true, ""));
  }

  void send_text(std::string text) { send(std::make_shared<const std::string>(std::move(text))); }

  void pump() {
    if (writing_ || !open_) {
      return;
    }
    std::shared_ptr<const std::string> next;
    if (!queue_.empty()) {
      next = std::move(queue_.front());
      queue_.pop_front();
    } else if (state_) {
      next = std::move(state_);
      state_.reset();
    } else {
      return;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(*next),
                    [self = shared_from_this(), next](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->abort();
                        return;
                      }
                      self->pump();
                    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  HmiServer::Core& core_;
  http::request<http::string_body> request_;
  beast::flat_buffer buffer_;
  std::string token_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::shared_ptr<const std::string> state_;
  bool writing_ = false;
  bool open_ = false;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
  HttpSession(tcp::socket&& socket, HmiServer::Core& core)
      : stream_(std::move(socket))
      , core_(core) {}

  void read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, request_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

private:
  void on_read(beast::error_code ec) {
    if (ec) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    const std::string host(request_[http::field::host]);
    if (!core_.origin.host_allowed(host)) {
      respond(plain(http::status::misdirected_request, "unknown Host: " + host.substr(0, 80)));
      return;
    }
    if (websocket::is_upgrade(request_)) {
      const std::string origin(request_[http::field::origin]);
      if (request_.target() != "/ws") {
        respond(plain(http::status::not_found, "the WebSocket is at /ws"));
      } else if (!core_.origin.origin_allowed(origin, host)) {
        respond(plain(http::status::forbidden, "Origin not allowed: " + origin.substr(0, 80)));
      } else if (core_.client_count.load() >= core_.params.max_clients) {
        respond(plain(http::status::service_unavailable, "too many pages connected"));
      } else {
        stream_.expires_never();
        std::make_shared<WsSession>(stream_.release_socket(), core_)->run(std::move(request_));
      }
      return;
    }
    respond(serve_page_file(request_, core_.params.web_root, core_.params.image));
  }

  http::response<http::string_body> plain(http::status status, const std::string& text) {
    http::response<http::string_body> res{status, request_.version()};
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.keep_alive(false);
    res.body() = text + "\n";
    res.prepare_payload();
    return res;
  }

  void respond(http::response<http::string_body> response) {
    auto res = std::make_shared<http::response<http::string_body>>(std::move(response));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec || res->need_eof()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->read();
                      });
  }

  beast::tcp_stream stream_;
  HmiServer::Core& core_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
};

} // namespace

void HmiServer::Core::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      return; // closed by shutdown()
    }
    std::make_shared<HttpSession>(std::move(socket), *this)->read();
    accept();
  });
}

void HmiServer::Core::flush() {
  std::optional<Snapshot> snapshot;
  std::vector<std::string> messages;
  {
    std::lock_guard lock(mutex);
    snapshot.swap(latest);
    messages.swap(outbox);
    posted = false;
  }
  std::vector<std::shared_ptr<WsSession>> live;
  for (auto it = sessions.begin(); it != sessions.end();) {
    if (auto s = it->lock()) {
      live.push_back(std::move(s));
      ++it;
    } else {
      it = sessions.erase(it);
    }
  }
  for (auto& m : messages) {
    auto text = std::make_shared<const std::string>(std::move(m));
    for (auto& s : live) {
      s->send(text);
    }
  }
  if (snapshot) {
    last_state = std::make_shared<const std::string>(to_json(*snapshot));
    for (auto& s : live) {
      s->send_state(last_state);
    }
  }
}

void HmiServer::Core::shutdown() {
  beast::error_code ignored;
  acceptor.close(ignored);
  for (auto& weak : sessions) {
    if (auto s = weak.lock()) {
      s->abort();
    }
  }
  io.stop();
}

HmiServer::HmiServer(HmiServerParams params, CommandHandler on_command)
    : core_(std::make_shared<Core>(std::move(params), std::move(on_command))) {
  Core& c = *core_;
  const std::string& listen = c.params.listen;
  const auto colon = listen.rfind(':');
  std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[') {
    host = host.substr(1, host.size() - 2);
  }
  const std::string port = colon == std::string::npos ? "" : listen.substr(colon + 1);
  beast::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec || port.empty()) {
    throw std::runtime_error("[hmi] listen \"" + listen + "\": not a numeric HOST:PORT");
  }
  if (!address.is_loopback() && !c.params.allow_remote) {
    throw std::runtime_error("[hmi] listen \"" + listen +
                             "\" is not loopback and allow_remote is not set");
  }
  const tcp::endpoint endpoint(address, static_cast<std::uint16_t>(std::stoi(port)));
  c.acceptor.open(endpoint.protocol(), ec);
  if (!ec) {
    c.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  }
  if (!ec) {
    c.acceptor.bind(endpoint, ec);
  }
  if (!ec) {
    c.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    throw std::runtime_error("[hmi] listen \"" + listen +
                             "\": cannot serve the page: " + ec.message());
  }
  c.bound_port = c.acceptor.local_endpoint().port();
  c.origin = WebOrigin(address, c.bound_port, c.params.allow_remote, c.params.origins);
  c.layout = std::make_shared<const std::string>(c.params.layout_json);
  c.accept();
}

HmiServer::~HmiServer() {
  stop();
}

void HmiServer::start() {
  Core& c = *core_;
  if (!c.thread.joinable()) {
    c.thread = std::thread([&c] {
      // Off the enable path: stationd's loop may run SCHED_FIFO (fastrack/controller/realtime.hpp),
      // and a thread inherits it; the page server must never compete with the loop or the
      // tool driver at their priority.
      controller::normal_priority();
      c.io.run();
    });
  }
}

void HmiServer::stop() {
  Core& c = *core_;
  if (c.thread.joinable()) {
    asio::post(c.io, [&c] { c.shutdown(); });
    c.thread.join();
  } else if (!c.io.stopped()) {
    c.shutdown();
  }
}

void HmiServer::publish(Snapshot snapshot) {
  Core& c = *core_;
  bool post = false;
  {
    std::lock_guard lock(c.mutex);
    c.latest = std::move(snapshot);
    post = !c.posted;
    c.posted = true;
  }
  if (post) {
    asio::post(c.io, [&c] { c.flush(); });
  }
}

void HmiServer::broadcast(std::string text) {
  Core& c = *core_;
  bool post = false;
  {
    std::lock_guard lock(c.mutex);
    c.outbox.push_back(std::move(text));
    post = !c.posted;
    c.posted = true;
  }
  if (post) {
    asio::post(c.io, [&c] { c.flush(); });
  }
}

std::uint16_t HmiServer::port() const {
  return core_->bound_port;
}

std::size_t HmiServer::clients() const {
  return core_->client_count.load();
}

std::filesystem::path default_web_root() {
  if (const char* env = std::getenv("FASTRACK_HMI_WEB"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    return "share/fastrack/hmi";
  }
  return exe.parent_path().parent_path() / "share" / "fastrack" / "hmi";
}

} // namespace fastrack::hmi

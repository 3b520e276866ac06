// The daemon's status socket: a local stream socket. A client sends one line —
// `status`, or an operator command (`cycle-start`, `cycle-stop`, `ack`,
// `reset`) — and gets one JSON line (StationStatus) back; then it is closed.
// `fastrack status` is the client.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace fastrack::controller {

class StatusServer {
public:
  /// Binds PATH (replacing a stale socket file); throws std::runtime_error naming it.
  StatusServer(boost::asio::io_context& io, std::filesystem::path path,
               std::function<std::string()> render,
               std::function<void(const std::string&)> on_command);
  ~StatusServer();
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  void stop();

private:
  void accept();
  void serve(std::shared_ptr<boost::asio::local::stream_protocol::socket> socket);

  std::filesystem::path path_;
  std::function<std::string()> render_;
  std::function<void(const std::string&)> on_command_;
  boost::asio::local::stream_protocol::acceptor acceptor_;
};

} // namespace fastrack::controller

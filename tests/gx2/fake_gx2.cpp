#include "fake_gx2.hpp"

#include <cerrno>
#include <fcntl.h>
#include <pty.h>
#include <stdexcept>
#include <termios.h>
#include <unistd.h>

namespace fastrack::testkit {

FakeGx2::FakeGx2(boost::asio::io_context& io, std::filesystem::path link)
    : link_(std::move(link))
    , io_(io)
    , master_(io) {
  int master = -1;
  char name[256] = {};
  if (::openpty(&master, &slave_, name, nullptr, nullptr) != 0) {
    throw std::runtime_error("openpty failed");
  }
  termios tio{};
  ::tcgetattr(slave_, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave_, TCSANOW, &tio);
  master_.assign(master);
  // Re-plug: the new device takes over the same path, atomically.
  const auto tmp = link_.string() + ".new";
  std::filesystem::remove(tmp);
  std::filesystem::create_symlink(name, tmp);
  std::filesystem::rename(tmp, link_);
  read_more();
}

FakeGx2::~FakeGx2() {
  unplug();
  life_.reset();
}

void FakeGx2::unplug() {
  boost::system::error_code ec;
  master_.close(ec);
  if (slave_ >= 0) {
    ::close(slave_);
    slave_ = -1;
  }
}

gx2::CbPacket FakeGx2::packet(std::uint64_t n) const {
  gx2::Gx2Sample s;
  s.accel_g = {static_cast<float>(n), 0.0F, -1.0F};
  s.rate_rads = {0.01F, 0.02F, 0.03F};
  s.mag_gauss = {0.2F, 0.0F, 0.4F};
  s.timer = static_cast<std::uint32_t>(first_timer + n * step);
  return gx2::encode_cb(s);
}

void FakeGx2::stream(std::uint64_t from, std::uint64_t count) {
  std::vector<std::uint8_t> out;
  for (std::uint64_t n = from; n < from + count; ++n) {
    const auto p = packet(n);
    out.insert(out.end(), p.begin(), p.end());
  }
  write_raw(out);
}

void FakeGx2::write_raw(std::span<const std::uint8_t> bytes) {
  // The host driver runs on the same io_context: while the pty is full, let it read.
  const int fd = master_.native_handle();
  std::size_t done = 0;
  while (done < bytes.size()) {
    const auto n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EAGAIN) {
        if (io_.poll_one() == 0) {
          ::usleep(500);
        }
        continue;
      }
      throw std::runtime_error("fake gx2: write failed");
    }
    done += static_cast<std::size_t>(n);
  }
}

void FakeGx2::read_more() {
  master_.async_read_some(boost::asio::buffer(rx_),
                          [this, alive = std::weak_ptr<int>(life_)](
                              const boost::system::error_code& ec, std::size_t n) {
                            if (alive.expired() || ec) {
                              return;
                            }
                            pending_.insert(pending_.end(), rx_, rx_ + n);
                            parse();
                            read_more();
                          });
}

void FakeGx2::parse() {
  while (!pending_.empty()) {
    const std::size_t len = gx2::request_length(pending_.front());
    if (len == 0) {
      pending_.erase(pending_.begin());
      continue;
    }
    if (pending_.size() < len) {
      return;
    }
    const std::vector<std::uint8_t> request(pending_.begin(),
                                            pending_.begin() + static_cast<std::ptrdiff_t>(len));
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(len));
    requests.push_back(request);
    switch (request[0]) {
    case gx2::StopContinuous:
      streaming = 0;
      break;
    case gx2::FirmwareVersion:
      write_raw(gx2::encode_firmware_version(4242));
      break;
    case gx2::DeviceIdentifier:
      write_raw(gx2::encode_device_identifier(request[1], "3DM-GX2 TEST"));
      break;
    case gx2::ContinuousMode:
      streaming = request[3];
      write_raw(gx2::encode_continuous_echo(request[3], first_timer));
      break;
    default:
      break;
    }
  }
}

} // namespace fastrack::testkit

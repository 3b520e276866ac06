// One Modbus connection with the errors spelled out (internal): every failed call throws
// LinkError naming the operation, the addresses, the map field and libmodbus' error text;
// every successful one stamps the link's last good exchange.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/toolctl/endpoint.hpp>
#include <fastrack/toolctl/modbus_context.hpp>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace fastrack::toolctl::detail {

class LinkError : public std::runtime_error {
public:
  LinkError(const std::string& what, int error_number)
      : std::runtime_error(what)
      , error_number_(error_number) {}
  int error_number() const { return error_number_; }

private:
  int error_number_;
};

class RegisterLink {
public:
  RegisterLink(Endpoint endpoint, int unit, double response_timeout_ms,
               std::atomic<TimeNs>& last_good);

  /// Also count every successful exchange in `count` (the driver's good-exchange counter).
  void count_good_in(std::atomic<std::uint64_t>& count) { good_count_ = &count; }

  void connect();
  void close();
  bool connected() const { return connected_; }

  void write_coil(int address, bool on, const char* name);
  void write_register(int address, std::uint16_t value, const char* name);
  void write_registers(int address, int count, const std::uint16_t* values, const char* name);
  void read_input_registers(int address, int count, std::uint16_t* dest, const char* name);
  void read_holding_registers(int address, int count, std::uint16_t* dest, const char* name);

private:
  [[noreturn]] void fail(const std::string& operation, int address, int count, const char* name,
                         int error_number);
  void good();

  Endpoint endpoint_;
  int unit_;
  std::uint32_t timeout_us_;
  std::atomic<TimeNs>& last_good_;
  std::atomic<std::uint64_t>* good_count_ = nullptr;
  ModbusContext ctx_;
  bool connected_ = false;
};

} // namespace fastrack::toolctl::detail

// Each key and value is serialised by nlohmann-json (escaping, shortest round-trip
// doubles); the object itself is appended field by field, in the order written.
#include <fastrack/plant/json_object.hpp>

#include <cmath>
#include <nlohmann/json.hpp>

namespace fastrack::plant::detail {

namespace {

std::string dumped(const nlohmann::json& value) {
  // Bytes that are not UTF-8 (a part id from a scanner) become U+FFFD, not an exception.
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

} // namespace

void JsonObject::key(std::string_view k) {
  if (out_.size() > 1) {
    out_ += ',';
  }
  out_ += dumped(std::string(k));
  out_ += ':';
}

JsonObject& JsonObject::text(std::string_view k, std::string_view value) {
  key(k);
  out_ += dumped(std::string(value));
  return *this;
}

JsonObject& JsonObject::text_or_null(std::string_view k, const std::optional<std::string>& value) {
  return value ? text(k, std::string_view(*value)) : null(k);
}

JsonObject& JsonObject::integer(std::string_view k, std::int64_t value) {
  key(k);
  out_ += dumped(value);
  return *this;
}

JsonObject& JsonObject::integer_or_null(std::string_view k,
                                        const std::optional<std::int64_t>& value) {
  return value ? integer(k, *value) : null(k);
}

JsonObject& JsonObject::real(std::string_view k, double value) {
  if (!std::isfinite(value)) {
    return null(k); // JSON has no NaN or infinity
  }
  key(k);
  out_ += dumped(value);
  return *this;
}

JsonObject& JsonObject::fixed(std::string_view k, std::int64_t value, int decimals) {
  // value / 10^decimals as the nearest double; its shortest round-trip text is the exact
  // decimal (1234 at 2 decimals: 12.34), trailing zeros left out.
  return real(k, static_cast<double>(value) / std::pow(10.0, decimals));
}

JsonObject& JsonObject::flag(std::string_view k, bool value) {
  key(k);
  out_ += dumped(value);
  return *this;
}

JsonObject& JsonObject::null(std::string_view k) {
  key(k);
  out_ += dumped(nullptr);
  return *this;
}

} // namespace fastrack::plant::detail

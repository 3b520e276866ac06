// truth.csv (wire.md §4): header check, field-by-field parsing with the column named.
#include <fastrack/session/session_error.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace fastrack::session {

namespace {

constexpr std::size_t kFields = 15;
constexpr std::array<const char*, kFields> kNames = {
    "t",    "px",   "py",   "pz",    "qw",   "qx",      "qy",           "qz",
    "tipx", "tipy", "tipz", "state", "bolt", "attempt", "expect_enable"};

struct Field {
  std::string_view text;
  std::size_t column = 0; // 1-based
};

class RowParser {
public:
  RowParser(const std::filesystem::path& file, std::size_t line)
      : file_(file)
      , line_(line) {}

  [[noreturn]] void fail(const Field& f, std::size_t index, const std::string& what) const {
    throw SessionError(file_, line_, std::string("field '") + kNames[index] + "': " + what,
                       f.column);
  }

  TimeNs time(const Field& f, std::size_t index) const {
    // SECONDS.FRACTION with 1..9 fraction digits, exact integer ns (no double rounding).
    const std::string_view s = f.text;
    std::size_t i = 0;
    std::int64_t secs = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      if (i >= 10) {
        fail(f, index, "seconds out of range");
      }
      secs = secs * 10 + (s[i] - '0');
      ++i;
    }
    if (i == 0 || i >= s.size() || s[i] != '.') {
      fail(f, index, "expected SECONDS.FRACTION, got '" + std::string(s) + "'");
    }
    ++i;
    std::int64_t frac = 0;
    std::size_t digits = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9' && digits < 9) {
      frac = frac * 10 + (s[i] - '0');
      ++i;
      ++digits;
    }
    if (digits == 0 || i != s.size()) {
      fail(f, index, "expected 1 to 9 fraction digits, got '" + std::string(s) + "'");
    }
    for (; digits < 9; ++digits) {
      frac *= 10;
    }
    return secs * 1'000'000'000 + frac;
  }

  double number(const Field& f, std::size_t index) const {
    double v = 0.0;
    const char* end = f.text.data() + f.text.size();
    const auto [ptr, ec] = std::from_chars(f.text.data(), end, v);
    if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
      fail(f, index, "expected a number, got '" + std::string(f.text) + "'");
    }
    return v;
  }

  /// All of fields [first, first+n) empty -> false; all present -> true; else an error.
  bool group(const std::array<Field, kFields>& fields, std::size_t first, std::size_t n) const {
    std::size_t present = 0;
    for (std::size_t i = first; i < first + n; ++i) {
      present += fields[i].text.empty() ? 0U : 1U;
    }
    if (present != 0 && present != n) {
      for (std::size_t i = first; i < first + n; ++i) {
        if (fields[i].text.empty()) {
          fail(fields[i], i, "empty while the rest of its group is given");
        }
      }
    }
    return present == n;
  }

private:
  const std::filesystem::path& file_;
  std::size_t line_;
};

void append_number(std::string& out, double v, int decimals) {
  std::array<char, 64> buf{};
  const int n = std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  out.append(buf.data(), static_cast<std::size_t>(n));
}

void append_time(std::string& out, TimeNs t) {
  std::array<char, 48> buf{};
  const bool micro = t % 1000 == 0;
  const int n = micro ? std::snprintf(buf.data(), buf.size(), "%lld.%06lld",
                                      static_cast<long long>(t / 1'000'000'000),
                                      static_cast<long long>((t % 1'000'000'000) / 1000))
                      : std::snprintf(buf.data(), buf.size(), "%lld.%09lld",
                                      static_cast<long long>(t / 1'000'000'000),
                                      static_cast<long long>(t % 1'000'000'000));
  out.append(buf.data(), static_cast<std::size_t>(n));
}

bool plain_text(std::string_view s) {
  for (const char c : s) {
    if (c == ',' || c == '\n' || c == '\r' || c == '"') {
      return false;
    }
  }
  return true;
}

} // namespace

bool is_truth_state(std::string_view state) {
  return state.empty() || state == "holder" || state == "moving" || state == "stationary" ||
         state == "fastening" || state == "freerun" || state == "shaking";
}

TruthReader::TruthReader(const std::filesystem::path& path)
    : path_(path)
    , in_(path) {
  if (!in_) {
    throw SessionError(path_, 0, "cannot open for reading");
  }
  if (!std::getline(in_, text_)) {
    throw SessionError(path_, 1,
                       "empty file: expected the header row " + std::string(kTruthHeader));
  }
  line_ = 1;
  if (!text_.empty() && text_.back() == '\r') {
    text_.pop_back();
  }
  if (text_ != kTruthHeader) {
    std::size_t col = 0;
    while (col < text_.size() && col < kTruthHeader.size() && text_[col] == kTruthHeader[col]) {
      ++col;
    }
    throw SessionError(path_, 1, "expected the header row " + std::string(kTruthHeader), col + 1);
  }
}

bool TruthReader::next(TruthRow& row) {
  while (std::getline(in_, text_)) {
    ++line_;
    if (!text_.empty() && text_.back() == '\r') {
      text_.pop_back();
    }
    if (text_.empty()) {
      continue;
    }
    std::array<Field, kFields> f;
    std::size_t start = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i <= text_.size(); ++i) {
      if (i == text_.size() || text_[i] == ',') {
        if (n == kFields) {
          throw SessionError(path_, line_, "more than 15 fields", start + 1);
        }
        f[n++] = Field{std::string_view(text_).substr(start, i - start), start + 1};
        start = i + 1;
      }
    }
    if (n != kFields) {
      throw SessionError(path_, line_,
                         "expected 15 fields, found " + std::to_string(n) + " (missing '" +
                             kNames[n] + "')",
                         text_.size() + 1);
    }
    const RowParser p(path_, line_);
    if (f[0].text.empty()) {
      p.fail(f[0], 0, "the time is required");
    }
    row.t = p.time(f[0], 0);
    row.position.reset();
    row.orientation.reset();
    row.tip.reset();
    if (p.group(f, 1, 3)) {
      row.position = Vec3(p.number(f[1], 1), p.number(f[2], 2), p.number(f[3], 3));
    }
    if (p.group(f, 4, 4)) {
      row.orientation =
          Quat(p.number(f[4], 4), p.number(f[5], 5), p.number(f[6], 6), p.number(f[7], 7));
    }
    if (p.group(f, 8, 3)) {
      row.tip = Vec3(p.number(f[8], 8), p.number(f[9], 9), p.number(f[10], 10));
    }
    if (!is_truth_state(f[11].text)) {
      p.fail(f[11], 11,
             "expected holder, moving, stationary, fastening, freerun, shaking or empty, got '" +
                 std::string(f[11].text) + "'");
    }
    row.state.assign(f[11].text);
    row.bolt.assign(f[12].text);
    row.attempt.reset();
    if (!f[13].text.empty()) {
      int v = 0;
      const char* end = f[13].text.data() + f[13].text.size();
      const auto [ptr, ec] = std::from_chars(f[13].text.data(), end, v);
      if (ec != std::errc() || ptr != end) {
        p.fail(f[13], 13, "expected an integer, got '" + std::string(f[13].text) + "'");
      }
      row.attempt = v;
    }
    row.expect_enable.reset();
    if (f[14].text == "1") {
      row.expect_enable = true;
    } else if (f[14].text == "0") {
      row.expect_enable = false;
    } else if (!f[14].text.empty()) {
      p.fail(f[14], 14, "expected 1, 0 or empty, got '" + std::string(f[14].text) + "'");
    }
    return true;
  }
  if (in_.bad()) {
    throw SessionError(path_, line_ + 1, "read error");
  }
  return false;
}

TruthWriter::TruthWriter(const std::filesystem::path& path)
    : path_(path)
    , out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) {
    throw SessionError(path_, 0, "cannot open for writing");
  }
  out_ << kTruthHeader << '\n';
}

void TruthWriter::write(const TruthRow& row) {
  if (row.t < 0) {
    throw SessionError(path_, 0, "negative time " + std::to_string(row.t));
  }
  if (!is_truth_state(row.state)) {
    throw SessionError(path_, 0, "state '" + row.state + "' is not one wire.md §4 allows");
  }
  if (!plain_text(row.bolt)) {
    throw SessionError(path_, 0, "bolt id '" + row.bolt + "' contains ',', a quote or a newline");
  }
  line_.clear();
  append_time(line_, row.t);
  const auto vec = [this](const std::optional<Vec3>& v) {
    for (std::size_t i = 0; i < 3; ++i) {
      line_.push_back(',');
      if (v) {
        append_number(line_, (*v)[i], 6);
      }
    }
  };
  vec(row.position);
  const std::array<double, 4> q =
      row.orientation ? std::array<double, 4>{row.orientation->w(), row.orientation->x(),
                                              row.orientation->y(), row.orientation->z()}
                      : std::array<double, 4>{};
  for (const double c : q) {
    line_.push_back(',');
    if (row.orientation) {
      append_number(line_, c, 9);
    }
  }
  vec(row.tip);
  line_.push_back(',');
  line_.append(row.state);
  line_.push_back(',');
  line_.append(row.bolt);
  line_.push_back(',');
  if (row.attempt) {
    line_.append(std::to_string(*row.attempt));
  }
  line_.push_back(',');
  if (row.expect_enable) {
    line_.push_back(*row.expect_enable ? '1' : '0');
  }
  line_.push_back('\n');
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  if (!out_) {
    throw SessionError(path_, 0, "write failed");
  }
}

void TruthWriter::flush() {
  out_.flush();
  if (!out_) {
    throw SessionError(path_, 0, "flush failed");
  }
}

} // namespace fastrack::session

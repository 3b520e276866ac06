#include "statement.hpp"

namespace fastrack::journal {

Journal::Statement::Statement(sqlite3* db, const char* sql, const std::filesystem::path& path)
    : db_(db)
    , path_(path) {
  check(sqlite3_prepare_v2(db_, sql, -1, &stmt_, nullptr), "preparing a statement");
}

Journal::Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

Journal::Statement& Journal::Statement::fresh() {
  sqlite3_reset(stmt_); // its code repeats the last step's error, already reported
  sqlite3_clear_bindings(stmt_);
  return *this;
}

Journal::Statement& Journal::Statement::bind_int(int index, std::int64_t value) {
  check(sqlite3_bind_int64(stmt_, index, value), "binding a value");
  return *this;
}

Journal::Statement& Journal::Statement::bind_real(int index, double value) {
  check(sqlite3_bind_double(stmt_, index, value), "binding a value");
  return *this;
}

Journal::Statement& Journal::Statement::bind_text(int index, const std::string& value) {
  check(sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()),
                          SQLITE_TRANSIENT),
        "binding a value");
  return *this;
}

Journal::Statement& Journal::Statement::bind_null(int index) {
  check(sqlite3_bind_null(stmt_, index), "binding a value");
  return *this;
}

bool Journal::Statement::step(const char* what) {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) {
    return true;
  }
  if (rc == SQLITE_DONE) {
    return false;
  }
  const std::string message = sqlite3_errmsg(db_);
  sqlite3_reset(stmt_);
  throw JournalError(path_, what, message);
}

std::string Journal::Statement::column_text(int col) const {
  const unsigned char* p = sqlite3_column_text(stmt_, col);
  if (p == nullptr) {
    return {};
  }
  return {reinterpret_cast<const char*>(p),
          static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col))};
}

void Journal::Statement::check(int rc, const char* what) const {
  if (rc != SQLITE_OK) {
    throw JournalError(path_, what, sqlite3_errmsg(db_));
  }
}

} // namespace fastrack::journal

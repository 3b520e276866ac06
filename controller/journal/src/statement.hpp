// A prepared SQLite statement that reports errors with the journal's path.
#pragma once

#include <fastrack/journal/journal.hpp>

#include <sqlite3.h>

#include <cstdint>
#include <string>

namespace fastrack::journal {

class Journal::Statement {
public:
  Statement(sqlite3* db, const char* sql, const std::filesystem::path& path);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  /// Ready for a new execution: previous results and bindings cleared.
  Statement& fresh();
  Statement& bind_int(int index, std::int64_t value);
  Statement& bind_real(int index, double value);
  Statement& bind_text(int index, const std::string& value);
  Statement& bind_null(int index);
  /// true while a row is available; throws JournalError naming `what`.
  bool step(const char* what);

  std::int64_t column_int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double column_real(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string column_text(int col) const;
  bool column_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

private:
  void check(int rc, const char* what) const;

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  const std::filesystem::path& path_;
};

} // namespace fastrack::journal

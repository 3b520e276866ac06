#include <fastrack/export/fastening_export.hpp>
#include <fastrack/plant/json_object.hpp>
#include <fastrack/plant/messages.hpp>

#include <sqlite3.h>

#include <charconv>
#include <cmath>
#include <ctime>
#include <memory>

namespace fastrack::exporting {

namespace {

struct Db {
  sqlite3* db = nullptr;
  ~Db() { sqlite3_close(db); }
};
struct Stmt {
  sqlite3_stmt* s = nullptr;
  ~Stmt() { sqlite3_finalize(s); }
};

std::runtime_error failure(const std::filesystem::path& path, const std::string& what,
                           sqlite3* db) {
  return std::runtime_error(path.string() + ": " + what + ": " +
                            (db != nullptr ? sqlite3_errmsg(db) : "out of memory"));
}

bool has_column(sqlite3* db, const char* table, const char* column) {
  Stmt q;
  const std::string sql = std::string("SELECT count(*) FROM pragma_table_info('") + table +
                          "') WHERE name = '" + column + "'";
  return sqlite3_prepare_v2(db, sql.c_str(), -1, &q.s, nullptr) == SQLITE_OK &&
         sqlite3_step(q.s) == SQLITE_ROW && sqlite3_column_int(q.s, 0) > 0;
}

std::string text(sqlite3_stmt* s, int col) {
  const unsigned char* p = sqlite3_column_text(s, col);
  return p == nullptr ? std::string()
                      : std::string(reinterpret_cast<const char*>(p),
                                    static_cast<std::size_t>(sqlite3_column_bytes(s, col)));
}

std::optional<std::string> optional_text(sqlite3_stmt* s, int col) {
  return sqlite3_column_type(s, col) == SQLITE_NULL ? std::nullopt
                                                    : std::optional<std::string>(text(s, col));
}

/// value / 10^decimals with exactly `decimals` digits (1234 at 2: "12.34", 2500: "25.00"),
/// the way the journal stores it.
std::string decimal(std::int64_t value, int decimals) {
  std::int64_t scale = 1;
  for (int i = 0; i < decimals; ++i) {
    scale *= 10;
  }
  const std::int64_t magnitude = value < 0 ? -value : value;
  std::string out = (value < 0 ? "-" : "") + std::to_string(magnitude / scale);
  if (decimals > 0) {
    std::string frac = std::to_string(magnitude % scale);
    frac.insert(0, static_cast<std::size_t>(decimals) - frac.size(), '0');
    out += "." + frac;
  }
  return out;
}

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) {
    return s;
  }
  std::string out = "\"";
  for (const char c : s) {
    out += c == '"' ? "\"\"" : std::string(1, c);
  }
  return out + "\"";
}

} // namespace

std::vector<ExportRow> read_fastenings(const std::filesystem::path& journal,
                                       const ExportFilter& filter, const config::Station* station) {
  Db db;
  if (sqlite3_open_v2(journal.c_str(), &db.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    throw failure(journal, "cannot open the journal", db.db);
  }
  sqlite3_busy_timeout(db.db, 5000);
  if (!has_column(db.db, "fastenings", "tip_x")) {
    throw std::runtime_error(journal.string() + ": not a fastrack journal (no fastenings table)");
  }
  const bool parts = has_column(db.db, "cycles", "part_id");
  const bool tightenings = has_column(db.db, "fastenings", "tightening_id");
  if (filter.part && !parts) {
    throw std::runtime_error(journal.string() +
                             ": --part: this journal records no part ids (no cycles.part_id)");
  }
  std::string sql =
      "SELECT f.id, f.cycle, c.station, " + std::string(parts ? "c.part_id" : "NULL") +
      ", f.bolt, f.sequence_index, f.attempt, f.pset, f.torque_target_cnm, f.final_torque_cnm,"
      " f.final_angle_ddeg, f.result, f.tip_x, f.tip_y, f.tip_z, f.identified_by, f.confidence, " +
      (tightenings ? "f.tightening_id" : "NULL") +
      ", f.time FROM fastenings f JOIN cycles c ON c.id = f.cycle WHERE 1";
  if (filter.since_ns) {
    sql += " AND f.time >= ?1";
  }
  if (filter.until_ns) {
    sql += " AND f.time < ?2";
  }
  if (filter.part) {
    sql += " AND c.part_id = ?3";
  }
  sql += " ORDER BY f.id";
  Stmt q;
  if (sqlite3_prepare_v2(db.db, sql.c_str(), -1, &q.s, nullptr) != SQLITE_OK) {
    throw failure(journal, "reading fastenings", db.db);
  }
  if (filter.since_ns) {
    sqlite3_bind_int64(q.s, 1, *filter.since_ns);
  }
  if (filter.until_ns) {
    sqlite3_bind_int64(q.s, 2, *filter.until_ns);
  }
  if (filter.part) {
    sqlite3_bind_text(q.s, 3, filter.part->c_str(), -1, SQLITE_TRANSIENT);
  }
  std::vector<ExportRow> rows;
  int rc = 0;
  while ((rc = sqlite3_step(q.s)) == SQLITE_ROW) {
    ExportRow r;
    r.id = sqlite3_column_int64(q.s, 0);
    r.cycle = sqlite3_column_int64(q.s, 1);
    r.station = text(q.s, 2);
    r.part_id = optional_text(q.s, 3);
    r.bolt = text(q.s, 4);
    r.sequence_index = sqlite3_column_int(q.s, 5);
    r.attempt = sqlite3_column_int(q.s, 6);
    r.pset = sqlite3_column_int(q.s, 7);
    r.torque_target_cnm = sqlite3_column_int(q.s, 8);
    r.final_torque_cnm = sqlite3_column_int(q.s, 9);
    r.final_angle_ddeg = sqlite3_column_int(q.s, 10);
    r.ok = text(q.s, 11) == "OK";
    for (int i = 0; i < 3; ++i) {
      r.tip[i] = sqlite3_column_double(q.s, 12 + i);
    }
    r.identified_by = text(q.s, 15);
    r.confidence = sqlite3_column_double(q.s, 16);
    r.tightening_id = optional_text(q.s, 17);
    r.time_ns = sqlite3_column_int64(q.s, 18);
    if (station != nullptr) {
      if (const int b = station->bolt_index(r.bolt); b >= 0) {
        const auto& p = station->bolts[static_cast<std::size_t>(b)].position;
        r.tip_error_mm = std::sqrt(std::pow(r.tip[0] - p[0], 2) + std::pow(r.tip[1] - p[1], 2) +
                                   std::pow(r.tip[2] - p[2], 2)) *
                         1e3;
      }
    }
    rows.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) {
    throw failure(journal, "reading fastenings", db.db);
  }
  return rows;
}

void write_csv(std::ostream& out, const std::vector<ExportRow>& rows) {
  out << "id,time,time_ns,station,cycle,part_id,bolt,sequence_index,attempt,pset,"
         "torque_target_nm,final_torque_nm,final_angle_deg,result,tip_x_m,tip_y_m,tip_z_m,"
         "tip_error_mm,identified_by,confidence,tightening_id\r\n";
  for (const ExportRow& r : rows) {
    out << r.id << ',' << plant::iso_time(r.time_ns) << ',' << r.time_ns << ','
        << csv_field(r.station) << ',' << r.cycle << ',' << csv_field(r.part_id.value_or("")) << ','
        << csv_field(r.bolt) << ',' << r.sequence_index << ',' << r.attempt << ',' << r.pset << ','
        << decimal(r.torque_target_cnm, 2) << ',' << decimal(r.final_torque_cnm, 2) << ','
        << decimal(r.final_angle_ddeg, 1) << ',' << (r.ok ? "OK" : "NOK") << ','
        << shortest(r.tip[0]) << ',' << shortest(r.tip[1]) << ',' << shortest(r.tip[2]) << ','
        << (r.tip_error_mm ? shortest(*r.tip_error_mm) : "") << ',' << csv_field(r.identified_by)
        << ',' << shortest(r.confidence) << ',' << csv_field(r.tightening_id.value_or(""))
        << "\r\n";
  }
}

void write_json(std::ostream& out, const std::vector<ExportRow>& rows) {
  out << "[";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ExportRow& r = rows[i];
    plant::detail::JsonObject o;
    o.integer("schema", plant::kSchema).integer("id", r.id).text("station", r.station);
    o.integer("cycle", r.cycle).text_or_null("part_id", r.part_id).text("bolt", r.bolt);
    o.integer("sequence_index", r.sequence_index).integer("attempt", r.attempt);
    o.integer("pset", r.pset).fixed("torque_target_nm", r.torque_target_cnm, 2);
    o.fixed("final_torque_nm", r.final_torque_cnm, 2)
        .fixed("final_angle_deg", r.final_angle_ddeg, 1);
    o.text("result", r.ok ? "OK" : "NOK");
    o.real("tip_x_m", r.tip[0]).real("tip_y_m", r.tip[1]).real("tip_z_m", r.tip[2]);
    if (r.tip_error_mm) {
      o.real("tip_error_mm", *r.tip_error_mm);
    } else {
      o.null("tip_error_mm");
    }
    o.text("identified_by", r.identified_by).real("confidence", r.confidence);
    o.text_or_null("tightening_id", r.tightening_id);
    o.integer("time_ns", r.time_ns).text("time", plant::iso_time(r.time_ns));
    out << (i == 0 ? "\n" : ",\n") << o.str();
  }
  out << (rows.empty() ? "]\n" : "\n]\n");
}

std::int64_t parse_time(const std::string& s) {
  const auto bad = [&s] {
    return std::invalid_argument("expected a UTC time like 2026-12-17T01:47:21Z, "
                                 "2026-12-17T01:47:21.5Z or 2026-12-17, or integer ns; found \"" +
                                 s + "\"");
  };
  if (!s.empty() && s.find_first_not_of("0123456789") == std::string::npos) {
    std::int64_t ns = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), ns);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      throw bad();
    }
    return ns;
  }
  std::tm tm{};
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, used = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2d%n", &year, &month, &day, &used) != 3 || used != 10) {
    throw bad();
  }
  std::int64_t fraction_ns = 0;
  std::string rest = s.substr(10);
  if (!rest.empty()) {
    if ((rest[0] != 'T' && rest[0] != ' ') ||
        std::sscanf(rest.c_str() + 1, "%2d:%2d:%2d%n", &hour, &minute, &second, &used) != 3 ||
        used != 8) {
      throw bad();
    }
    rest = rest.substr(9);
    if (!rest.empty() && rest[0] == '.') {
      std::size_t n = 1;
      std::int64_t scale = 100'000'000;
      while (n < rest.size() && rest[n] >= '0' && rest[n] <= '9') {
        fraction_ns += (rest[n] - '0') * scale;
        scale /= 10;
        ++n;
      }
      if (n == 1 || n > 10) {
        throw bad();
      }
      rest = rest.substr(n);
    }
    if (rest != "Z" && !rest.empty()) {
      throw bad();
    }
  }
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60) {
    throw bad();
  }
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  const std::time_t t = timegm(&tm);
  return static_cast<std::int64_t>(t) * 1'000'000'000 + fraction_ns;
}

} // namespace fastrack::exporting

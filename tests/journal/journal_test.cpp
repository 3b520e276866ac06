// Schema, round trip, WAL, the open cycle for recovery, and errors that name the file.
#include "journal_fixture.hpp"

#include <sqlite3.h>

#include <fstream>

namespace fastrack::journal::testing {
namespace {

/// A second, raw connection, to look at the file the way any other SQLite client would.
struct Raw {
  sqlite3* db = nullptr;
  explicit Raw(const std::filesystem::path& p) {
    EXPECT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
  }
  ~Raw() { sqlite3_close(db); }
  std::string text(const char* sql) {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    std::string out;
    if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0) != nullptr) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    }
    sqlite3_finalize(s);
    return out;
  }
  void exec(const char* sql) {
    ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  }
};

TEST_F(JournalTest, CreatesTheSchemaWithItsVersion) {
  const auto path = dir / "journal.db";
  { Journal j(path); }
  Raw raw(path);
  EXPECT_EQ(raw.text("PRAGMA user_version"), "2");
  EXPECT_EQ(raw.text("SELECT group_concat(name, ',') FROM (SELECT name FROM sqlite_schema"
                     " WHERE type = 'table' ORDER BY name)"),
            "cycles,events,fastenings,outbox,sqlite_sequence");
  const std::string fastening_columns =
      raw.text("SELECT group_concat(name, ',') FROM pragma_table_info('fastenings')");
  EXPECT_EQ(fastening_columns,
            "id,cycle,bolt,sequence_index,attempt,pset,torque_target_cnm,result,final_torque_cnm,"
            "final_angle_ddeg,tip_x,tip_y,tip_z,identified_by,confidence,time,tightening_id");
  EXPECT_EQ(raw.text("SELECT group_concat(name, ',') FROM pragma_table_info('events')"),
            "id,cycle,time,kind,bolt_at,bolt_due,message");
  EXPECT_EQ(raw.text("SELECT group_concat(name, ',') FROM pragma_table_info('cycles')"),
            "id,station,sequence,started,ended,state,part_id");
}

TEST_F(JournalTest, KeepsThePartIdOfACycleAndNullWithoutOne) {
  const auto path = dir / "journal.db";
  Journal j(path);
  const auto with = j.start_cycle("st", {"B1", "B2"}, 1, std::string("VIN-4711 'a'"));
  const auto without = j.start_cycle("st", {"B1"}, 2);
  EXPECT_EQ(j.cycle(with)->part_id, std::optional<std::string>("VIN-4711 'a'"));
  EXPECT_EQ(j.cycle(without)->part_id, std::nullopt);
  Raw raw(path);
  EXPECT_EQ(
      raw.text(
          ("SELECT part_id IS NULL FROM cycles WHERE id = " + std::to_string(without)).c_str()),
      "1");
  j.set_part_id(without, "scanned-later");
  EXPECT_EQ(j.cycle(without)->part_id, std::optional<std::string>("scanned-later"));
  EXPECT_THROW(j.set_part_id(without + 100, "x"), JournalError);
}

// A journal written by the previous release (schema 1, as its kSchemaV1 created it)
// is migrated in place: its rows stay, cycles gain part_id (NULL), the version is 2.
TEST_F(JournalTest, MigratesAVersionOneJournalInPlace) {
  const auto path = dir / "journal.db";
  {
    Raw raw(path);
    raw.exec(R"sql(
CREATE TABLE cycles (id INTEGER PRIMARY KEY, station TEXT NOT NULL, sequence TEXT NOT NULL,
  started INTEGER NOT NULL, ended INTEGER,
  state TEXT NOT NULL CHECK (state IN ('open', 'complete', 'aborted')));
CREATE TABLE fastenings (id INTEGER PRIMARY KEY, cycle INTEGER NOT NULL REFERENCES cycles(id),
  bolt TEXT NOT NULL, sequence_index INTEGER NOT NULL, attempt INTEGER NOT NULL,
  pset INTEGER NOT NULL, torque_target_cnm INTEGER NOT NULL,
  result TEXT NOT NULL CHECK (result IN ('OK', 'NOK')), final_torque_cnm INTEGER NOT NULL,
  final_angle_ddeg INTEGER NOT NULL, tip_x REAL NOT NULL, tip_y REAL NOT NULL,
  tip_z REAL NOT NULL, identified_by TEXT NOT NULL, confidence REAL NOT NULL,
  time INTEGER NOT NULL);
CREATE TABLE events (id INTEGER PRIMARY KEY, cycle INTEGER REFERENCES cycles(id),
  time INTEGER NOT NULL, kind TEXT NOT NULL, bolt_at TEXT NOT NULL, bolt_due TEXT NOT NULL,
  message TEXT NOT NULL);
INSERT INTO cycles (station, sequence, started, state) VALUES ('old', 'B1,B2', 5, 'open');
PRAGMA user_version = 1;
)sql");
  }
  Journal j(path);
  const auto open = j.open_cycle();
  ASSERT_TRUE(open.has_value());
  EXPECT_EQ(open->cycle.station, "old");
  EXPECT_EQ(open->cycle.sequence, (std::vector<std::string>{"B1", "B2"}));
  EXPECT_EQ(open->cycle.part_id, std::nullopt);
  const auto next = j.start_cycle("st", {"B1"}, 9, std::string("P-1"));
  EXPECT_EQ(j.cycle(next)->part_id, std::optional<std::string>("P-1"));
  Raw raw(path);
  EXPECT_EQ(raw.text("PRAGMA user_version"), "2");
}

TEST_F(JournalTest, RunsInWalMode) {
  const auto path = dir / "journal.db";
  Journal j(path);
  const auto id = j.start_cycle("st", {"B1"}, 1);
  j.record_fastening(make_fastening(id, 0, true));
  EXPECT_TRUE(std::filesystem::exists(dir / "journal.db-wal"));
  Raw raw(path);
  EXPECT_EQ(raw.text("PRAGMA journal_mode"), "wal"); // persistent in the file
  // A reader sees the committed result while the writer stays open.
  EXPECT_EQ(raw.text("SELECT result FROM fastenings"), "OK");
}

TEST_F(JournalTest, ReopensAnExistingJournal) {
  const auto path = dir / "journal.db";
  std::int64_t id = 0;
  {
    Journal j(path);
    id = j.start_cycle("st", {"B1", "B2"}, 5);
  }
  Journal again(path);
  ASSERT_TRUE(again.cycle(id).has_value());
  EXPECT_EQ(again.cycle(id)->sequence, (std::vector<std::string>{"B1", "B2"}));
}

TEST_F(JournalTest, RoundTripsCyclesFasteningsAndEvents) {
  const auto path = dir / "journal.db";
  std::int64_t id = 0;
  std::vector<FasteningRecord> written;
  {
    Journal j(path);
    id = j.start_cycle("thesis-testbed", {"B1", "B4", "B5"}, 1000);
    written = {make_fastening(id, 0, true), make_fastening(id, 1, false, 1),
               make_fastening(id, 1, true, 2)};
    for (const auto& f : written) {
      j.record_fastening(f);
    }
    j.record_event({id, 2000, "Blocked", "B5", "B4", "Blocked: tip at B5, due B4"});
    j.record_event({std::nullopt, 50, "Fault", "", "", "Fault: IMU stale"});
    j.end_cycle(id, 9000, CycleState::Aborted);
  }
  Journal j(path);
  const auto c = j.cycle(id);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->station, "thesis-testbed");
  EXPECT_EQ(c->sequence, (std::vector<std::string>{"B1", "B4", "B5"}));
  EXPECT_EQ(c->started, 1000);
  EXPECT_EQ(c->ended, std::optional<TimeNs>(9000));
  EXPECT_EQ(c->state, CycleState::Aborted);
  EXPECT_EQ(j.fastenings(id), written);
  const auto events = j.events(id);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0],
            (EventRecord{id, 2000, "Blocked", "B5", "B4", "Blocked: tip at B5, due B4"}));
  const auto loose = j.events(std::nullopt);
  ASSERT_EQ(loose.size(), 1u);
  EXPECT_EQ(loose[0].message, "Fault: IMU stale");
  EXPECT_FALSE(j.open_cycle().has_value());
}

TEST_F(JournalTest, OpenCycleIsTheLastUnfinishedWithItsOkBolts) {
  Journal j(dir / "journal.db");
  const auto done = j.start_cycle("st", {"B1", "B2"}, 1);
  j.record_fastening(make_fastening(done, 0, true));
  j.end_cycle(done, 2, CycleState::Complete);
  EXPECT_FALSE(j.open_cycle().has_value());

  const auto open = j.start_cycle("st", {"B1", "B2", "B3", "B4"}, 3);
  j.record_fastening(make_fastening(open, 0, true));
  j.record_fastening(make_fastening(open, 1, false)); // NOK does not count
  auto oc = j.open_cycle();
  ASSERT_TRUE(oc.has_value());
  EXPECT_EQ(oc->cycle.id, open);
  EXPECT_EQ(oc->ok_positions(), std::vector<int>{0});
  EXPECT_EQ(oc->resume_position(), 1);
  j.record_fastening(make_fastening(open, 1, true, 2));
  j.record_fastening(make_fastening(open, 3, true));
  oc = j.open_cycle();
  EXPECT_EQ(oc->ok_positions(), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(oc->resume_position(), 2);
  j.record_fastening(make_fastening(open, 2, true));
  EXPECT_EQ(j.open_cycle()->resume_position(), 4); // all OK, never ended
  j.end_cycle(open, 4, CycleState::Complete);
  EXPECT_FALSE(j.open_cycle().has_value());
}

TEST_F(JournalTest, OpenCycleKnowsTheSkippedBoltsAndWho) {
  Journal j(dir / "journal.db");
  const auto open = j.start_cycle("st", {"B1", "B2", "B3", "B4"}, 3);
  j.record_fastening(make_fastening(open, 0, true));
  j.record_event({open, 4, "BoltSkipped", "", "B2", "BoltSkipped: B2 left unfastened (by sup)"});
  j.record_event({open, 5, "Blocked", "B2", "B3", "Blocked"}); // not a skip
  auto oc = j.open_cycle();
  ASSERT_TRUE(oc.has_value());
  ASSERT_EQ(oc->skipped.size(), 1U);
  EXPECT_EQ(oc->skipped[0].message, "BoltSkipped: B2 left unfastened (by sup)");
  EXPECT_EQ(oc->skipped_positions(), std::vector<int>{1});
  EXPECT_EQ(oc->resume_position(), 2); // neither OK nor skipped
  j.record_event({open, 6, "BoltSkipped", "", "B3", "BoltSkipped: B3"});
  j.record_fastening(make_fastening(open, 3, true));
  EXPECT_EQ(j.open_cycle()->resume_position(), 4); // every bolt OK or skipped
  j.end_cycle(open, 7, CycleState::Aborted);
  EXPECT_FALSE(j.open_cycle().has_value());
}

TEST_F(JournalTest, EndingACycleTwiceIsAnError) {
  Journal j(dir / "journal.db");
  const auto id = j.start_cycle("st", {"B1"}, 1);
  j.end_cycle(id, 2, CycleState::Complete);
  EXPECT_THROW(j.end_cycle(id, 3, CycleState::Aborted), JournalError);
  EXPECT_THROW(j.end_cycle(id + 1, 3, CycleState::Aborted), JournalError);
  EXPECT_THROW(j.end_cycle(id, 3, CycleState::Open), JournalError);
}

TEST_F(JournalTest, ErrorsNameTheFileAndSqlitesMessage) {
  const auto path = dir / "missing" / "journal.db";
  try {
    Journal j(path);
    FAIL() << "opened a journal in a directory that does not exist";
  } catch (const JournalError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unable to open database file"), std::string::npos)
        << e.what();
  }
  Journal j(dir / "journal.db");
  try {
    j.record_fastening(make_fastening(42, 0, true)); // no cycle 42
    FAIL() << "recorded a fastening of a cycle that does not exist";
  } catch (const JournalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "journal.db").string()), std::string::npos) << what;
    EXPECT_NE(what.find("recording a fastening"), std::string::npos) << what;
    EXPECT_NE(what.find("FOREIGN KEY constraint failed"), std::string::npos) << what;
  }
  // The statement is usable again after the error.
  const auto id = j.start_cycle("st", {"B1"}, 1);
  j.record_fastening(make_fastening(id, 0, true));
  EXPECT_EQ(j.fastenings(id).size(), 1u);
}

TEST_F(JournalTest, KeepsTheControllersTighteningIdOrNull) {
  const auto path = dir / "journal.db";
  Journal j(path);
  const auto cycle = j.start_cycle("S1", {"B1", "B2"}, 1);
  FasteningRecord with_id = make_fastening(cycle, 0, true);
  with_id.tightening_id = "184887";
  j.record_fastening(with_id);
  j.record_fastening(make_fastening(cycle, 1, true)); // a Modbus controller gives none
  const auto rows = j.fastenings(cycle);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0], with_id);
  EXPECT_FALSE(rows[1].tightening_id.has_value());
  Raw raw(path);
  EXPECT_EQ(raw.text("SELECT count(*) FROM fastenings WHERE tightening_id IS NULL"), "1");
}

TEST_F(JournalTest, MigratesAVersion1JournalInPlace) {
  const auto path = dir / "journal.db";
  std::int64_t cycle = 0;
  {
    Journal j(path);
    cycle = j.start_cycle("S1", {"B1", "B2"}, 1);
    j.record_fastening(make_fastening(cycle, 0, true));
  }
  {
    // What a version-1 build left: no tightening_id column, user_version 1.
    Raw raw(path);
    raw.exec("ALTER TABLE fastenings DROP COLUMN tightening_id; ALTER TABLE cycles DROP COLUMN "
             "part_id; DROP TABLE outbox; PRAGMA user_version = 1;");
  }
  Journal j(path);
  FasteningRecord second = make_fastening(cycle, 1, true);
  second.tightening_id = "7";
  j.record_fastening(second);
  const auto rows = j.fastenings(cycle);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0], make_fastening(cycle, 0, true)) << "the old row is kept, its id NULL";
  EXPECT_EQ(rows[1], second);
  Raw raw(path);
  EXPECT_EQ(raw.text("PRAGMA user_version"), "2");
}

TEST_F(JournalTest, RejectsAnotherSchemaVersion) {
  const auto path = dir / "journal.db";
  {
    Raw raw(path);
    raw.exec("CREATE TABLE cycles (id INTEGER PRIMARY KEY); PRAGMA user_version = 7;");
  }
  try {
    Journal j(path);
    FAIL() << "opened a version-7 journal";
  } catch (const JournalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("schema version 7"), std::string::npos) << what;
  }
}

TEST_F(JournalTest, RejectsADatabaseThatIsNotAJournal) {
  const auto path = dir / "other.db";
  {
    Raw raw(path);
    raw.exec("CREATE TABLE parts (serial TEXT)");
  }
  EXPECT_THROW(Journal{path}, JournalError);
}

TEST_F(JournalTest, RejectsAFileThatIsNotADatabase) {
  const auto path = dir / "notes.txt";
  std::ofstream(path) << "this is not an SQLite database, just some text long enough to matter\n";
  try {
    Journal j(path);
    FAIL() << "opened a text file";
  } catch (const JournalError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST_F(JournalTest, RejectsBoltIdsWithAComma) {
  Journal j(dir / "journal.db");
  EXPECT_THROW(j.start_cycle("st", {"B1,B2"}, 1), JournalError);
}

} // namespace
} // namespace fastrack::journal::testing

namespace fastrack::journal::testing {
namespace {

TEST_F(JournalTest, ACycleIdReservedAheadIsTheRowsId) {
  Journal j(dir / "j.db");
  EXPECT_EQ(j.last_cycle_id(), 0);
  const std::int64_t first = j.start_cycle("S", {"B1"}, 1);
  EXPECT_EQ(j.last_cycle_id(), first);
  // A writer thread's caller reserves last + 1 and writes the row later with it.
  const std::int64_t reserved = j.last_cycle_id() + 1;
  EXPECT_EQ(j.start_cycle("S", {"B1", "B2"}, 2, std::nullopt, reserved), reserved);
  j.record_fastening(make_fastening(reserved, 0, true));
  const auto open = j.open_cycle();
  ASSERT_TRUE(open);
  EXPECT_EQ(open->cycle.id, reserved);
  EXPECT_EQ(open->ok.size(), 1U);
  EXPECT_THROW(j.start_cycle("S", {"B1"}, 3, std::nullopt, reserved), JournalError)
      << "an id is used once";
}

} // namespace
} // namespace fastrack::journal::testing
